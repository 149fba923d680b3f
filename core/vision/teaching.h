#ifndef SEEKMAP_CORE_VISION_TEACHING_H_
#define SEEKMAP_CORE_VISION_TEACHING_H_

// Teaching an object from two views (seed section 4.1): the user shows the
// camera a view without the object, then the same view with it. The object is
// what changed: the per-pixel difference is thresholded automatically and the
// binary result cleaned by erode - dilate - erode, where the growing step may
// only take pixels that differ from the background image.
//
// Pure: no files, no threads. Images come in decoded (cv::Mat, BGR 8UC3 or
// grey 8UC1); the caller owns them, results are fresh copies.

#include <cstdint>
#include <opencv2/core.hpp>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace seekmap::vision {

struct TeachingOptions {
  // Before the difference, the background view is mapped per channel by the
  // gain and offset that best explain the with-object view (least squares on
  // every 4th pixel of every 4th row, refitted once without the pixels whose
  // residual exceeds 3 robust sigmas: the object's). Compensates auto exposure
  // and light drift between the two shots. Gains outside [0.5, 2] are taken as
  // a failed fit: no compensation.
  bool compensate_brightness = true;

  // Thresholds tried on the difference image (inclusive); a pixel is kept by
  // threshold t when its difference is > t. The seed tries 1..150.
  int min_threshold = 1;
  int max_threshold = 150;

  // Threshold score: spatial variance of the kept pixels, divided by
  // (width^2 + height^2) so that it is resolution independent (a uniform
  // spread over the image scores 1/12), plus
  //   discarded_pixel_penalty * (pixels not kept) / (pixels in the image).
  // Reading of the seed's "penalty linear in their count": the variance alone
  // always prefers the highest threshold (fewer pixels, less spread), so the
  // linear term must cost every pixel the threshold throws away. Thresholds
  // keeping more than max_mask_fraction of the image are not candidates (such
  // a mask would be refused anyway). Working range of the weight: keeping
  // noise (fraction g of the image, object fraction f) must cost more variance
  // than it saves penalty, w < 1 / (12 (f + g)), about 0.1 for f + g <= 0.8;
  // a higher weight keeps noise, a lower one lets elongated objects lose their
  // far, weakly different parts to a high threshold, which the growing step
  // (2.) then brings back. On the KO8 composites (teaching_ko8_test) 0.05 /
  // 0.1 / 0.2 give 97.5% / 97.6% / 96.8% of masks with IoU >= 0.85 (without
  // brightness compensation: 96.5% / 95.8% / 69.6%).
  double discarded_pixel_penalty = 0.1;

  // Morphology (square kernels, side in pixels, odd, >= 1; 1 = off).
  // 1. erode: removes noise specks thinner than the kernel.
  int erode_kernel_px = 3;
  // 2. growing: the eroded seeds grow, until stable, into every 8-connected
  //    pixel whose difference is > the grow threshold (a morphological
  //    reconstruction, i.e. hysteresis thresholding). Our reading of "growing
  //    takes pixels from the original image": it only takes pixels that differ
  //    from the background image, however far they reach, so that parts of the
  //    object with a weak difference (a thin blade, a colour close to the
  //    background's) come back while the background cannot.
  //    grow threshold = min(chosen threshold, max(min_grow_threshold, noise
  //    floor)), noise floor = median + noise_floor_mads * 1.4826 * MAD of the
  //    difference image (robust while the object covers < 50% of it).
  bool grow = true;
  double noise_floor_mads = 4.0;
  int min_grow_threshold = 4;
  // 3. closing (dilate then erode, unconstrained) to bridge thin gaps, the
  //    final erode of the seed's erode - dilate - erode.
  int close_kernel_px = 5;
  // Then: holes inside the outer contours are filled (the object is seen as a
  // solid silhouette) and connected components smaller than
  // min_component_fraction of the largest one are dropped.
  bool fill_holes = true;
  double min_component_fraction = 0.1;

  // Limits on the mask (both teaching paths): at least min_mask_pixels AND
  // min_mask_fraction of the image, at most max_mask_fraction of it.
  int min_mask_pixels = 100;
  double min_mask_fraction = 0.001;
  double max_mask_fraction = 0.6;

  // Limits on the image: each side within [min_image_side_px,
  // max_image_side_px]. 32 px is too small to compute any descriptor over;
  // 4096 px bounds memory and time (about 50 ms at 640x480).
  int min_image_side_px = 32;
  int max_image_side_px = 4096;

  // OK or InvalidArgument naming the field.
  absl::Status Validate() const;
};

struct TeachingResult {
  cv::Mat mask;           // 8UC1, 255 = object, 0 = background; image size.
  cv::Mat masked_image;   // the object image with background pixels set to 0.
  cv::Rect bounding_box;  // tight box of the mask, image pixels.
  int mask_pixels = 0;
  // Chosen difference threshold and its score (-1 / 0 when taught from a mask).
  int threshold = -1;
  double threshold_score = 0.0;
  int grow_threshold = -1;
};

// Teaches from a view without the object (`background`) and the same view with
// it (`with_object`). Both BGR 8UC3 (or both grey 8UC1), same size. Errors
// (InvalidArgument, message says what): empty image, type or size mismatch,
// image too small/large, no difference above min_threshold, mask empty after
// the clean-up, mask too small or too large.
absl::StatusOr<TeachingResult> TeachFromPair(const cv::Mat& background, const cv::Mat& with_object,
                                             const TeachingOptions& options = {});

// Teaches from an image and a given mask (8UC1, non-zero = object, same size).
// Same limits as TeachFromPair; the mask is binarised, not cleaned.
absl::StatusOr<TeachingResult> TeachFromMask(const cv::Mat& image, const cv::Mat& mask,
                                             const TeachingOptions& options = {});

// Building blocks, public for the tests and the benchmark.

// Per-pixel absolute difference, maximum over channels: 8UC1.
cv::Mat DifferenceImage(const cv::Mat& a, const cv::Mat& b);

// `background` mapped per channel by the robust gain/offset fit onto
// `with_object` described at TeachingOptions::compensate_brightness (same
// size and type, 8UC1 or 8UC3).
cv::Mat CompensateBrightness(const cv::Mat& background, const cv::Mat& with_object);

struct ThresholdChoice {
  int threshold = -1;  // -1: no threshold keeps any pixel.
  double score = 0.0;
  int64_t kept_pixels = 0;
};

// Threshold search on an 8UC1 difference image: one pass accumulating, per
// difference value, the count and the sums of x, y, x^2 and y^2; suffix sums
// then give every threshold's variance in O(256).
ThresholdChoice SearchThreshold(const cv::Mat& difference, const TeachingOptions& options);

// Reference implementation that rescans the image for every threshold (what
// the seed describes literally). Same result as SearchThreshold; kept as the
// baseline of teaching_benchmark and as the oracle of the tests.
ThresholdChoice SearchThresholdNaive(const cv::Mat& difference, const TeachingOptions& options);

// median + noise_floor_mads * 1.4826 * MAD of an 8UC1 difference image.
int NoiseFloor(const cv::Mat& difference, const TeachingOptions& options);

// The clean-up of steps 1-3 and the hole filling / component filter, on the
// binary `difference > threshold`, growing into `difference > grow_threshold`
// (grow_threshold <= threshold). Returns an 8UC1 0/255 mask.
cv::Mat CleanMask(const cv::Mat& difference, int threshold, int grow_threshold,
                  const TeachingOptions& options);

}  // namespace seekmap::vision

#endif  // SEEKMAP_CORE_VISION_TEACHING_H_
