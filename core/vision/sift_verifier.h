#ifndef SEEKMAP_CORE_VISION_SIFT_VERIFIER_H_
#define SEEKMAP_CORE_VISION_SIFT_VERIFIER_H_

// SIFT verification of a zoomed view (seed section 4.3): the colour-histogram
// detector proposes, the camera zooms in, and SIFT (Lowe, IJCV 2004) decides.
// The model is computed once from the masked training image and stored as
// bytes; verification matches the view's keypoints against it with Lowe's
// ratio test (Sec. 7.1) and counts the matches inside a region.
//
// Pure: no files, no threads. The functions keep no state (a cv::SIFT per
// call), so concurrent calls are safe.

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace seekmap::vision {

struct SiftModel {
  int image_width = 0, image_height = 0;  // of the training image
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // keypoints.size() x 128, CV_32F
};

// Computes the model of `image` (BGR 8UC3 or grey 8UC1) with keypoints only
// where `mask` (8UC1, same size, non-zero = object) is set; an empty mask
// means the whole image. InvalidArgument: empty image, wrong types or sizes,
// no keypoint found (an untextured object cannot be verified by SIFT).
absl::StatusOr<SiftModel> BuildSiftModel(const cv::Mat& image, const cv::Mat& mask = cv::Mat());

// Binary, little-endian:
//   "SKSM" | version u8 (= 1) | width u32 | height u32 | count u32 | dims u32
//   | count x (x, y, size, angle, response f32; octave, class_id i32)
//   | count x dims f32 descriptors.
std::string SerializeSiftModel(const SiftModel& model);
// InvalidArgument naming the problem and the byte offset: bad magic, unknown
// version, truncated data, trailing bytes, dims other than 128, a count that
// does not fit the data, non-finite keypoint or descriptor values.
absl::StatusOr<SiftModel> ParseSiftModel(std::string_view bytes);

struct SiftVerifierOptions {
  // Lowe's ratio test: best distance < ratio * second best.
  double ratio = 0.8;
  // Recognised when the matches inside the region reach
  //   max(min_matches, ceil(min_match_fraction * model keypoints)):
  // the object-dependent threshold of the seed, 1/20 of the model's
  // keypoints, and at least 6 so that a poorly textured object (40 keypoints
  // -> 2) is not recognised on two chance matches.
  double min_match_fraction = 1.0 / 20.0;
  int min_matches = 6;
  // Geometric consistency: only matches that one similarity transform
  // (rotation, scale, translation; cv::estimateAffinePartial2D with RANSAC)
  // maps from the model onto the view within this fraction of the view's
  // diagonal count. Chance matches on a textured background (a kitchen
  // photograph) scatter and do not; an object seen does. 0: no check (the
  // seed's count).
  double geometric_tolerance = 0.05;

  absl::Status Validate() const;
};

struct SiftVerification {
  bool recognised = false;
  // Ratio-test matches whose view keypoint is in the region (with the
  // geometric check: those consistent with the best similarity transform).
  int matches = 0;
  int required_matches = 0;  // the threshold they were compared with
  // Verified position in view pixels: per-axis median of the matched view
  // keypoints in the region; NaN when matches == 0.
  double x = 0.0, y = 0.0;
};

int RequiredMatches(const SiftModel& model, const SiftVerifierOptions& options);

// Verifies `view` (BGR 8UC3 or grey 8UC1: the zoomed camera image) against the
// model. Matches are counted inside `region` (view pixels) when given, else in
// the whole view. InvalidArgument: empty view, wrong type, region not
// intersecting the view, empty model, invalid options.
absl::StatusOr<SiftVerification> VerifySift(const SiftModel& model, const cv::Mat& view,
                                            const std::optional<cv::Rect>& region = std::nullopt,
                                            const SiftVerifierOptions& options = {});

}  // namespace seekmap::vision

#endif  // SEEKMAP_CORE_VISION_SIFT_VERIFIER_H_
