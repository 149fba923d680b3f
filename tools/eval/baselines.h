#ifndef SEEKMAP_TOOLS_EVAL_BASELINES_H_
#define SEEKMAP_TOOLS_EVAL_BASELINES_H_

// Baseline object detectors for `seekmap-eval detect --method ...`: what a
// robot would get from stock OpenCV, to put the RFCH detector's rates in
// context. Each reports the strongest hypothesis (one pixel) per scene.
//   "backproject": hue-saturation histogram of the masked object (30 x 32
//       bins), cv::calcBackProject on the scene, sum over a window of the
//       object's mask bounding box, argmax (Swain & Ballard 1991).
//   "sift": SIFT keypoints of the masked object, Lowe's ratio test (0.8),
//       RANSAC cv::findHomography (what find_object_2d does); strongest =
//       object centre projected by the homography; without a usable homography
//       the centre of the densest cluster of matched scene keypoints; NotFound
//       when no match survives the ratio test (the caller counts a miss: no
//       fallback to the image centre, which would score about 93% on KO8
//       plain for nothing).
//   "template": cv::matchTemplate of the masked object crop, TM_CCOEFF_NORMED
//       with the mask, at scales 0.5, 0.6, ..., 1.5; strongest = mask centre
//       of the best match over all scales.
// Cost per 320x240 KO8 scene (plain protocol, this 2-core machine while
// shared): backproject 4-6 ms, sift 65 ms, template 1.7 s (11 masked
// matchTemplate calls; the masked TM_CCOEFF_NORMED is ~2.4x slower than an
// unmasked one).
// Not thread-safe; one detector per thread.

#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace seekmap::eval {

// One object at detection scale: BGR 8UC3 image, 8UC1 mask (non-zero = object).
struct BaselineObject {
  std::string name;
  cv::Mat image;
  cv::Mat mask;
};
struct BaselineHypothesis {
  double x = 0, y = 0, score = 0;
};  // pixels of the scene given

class BaselineDetector {
 public:
  virtual ~BaselineDetector() = default;
  // InvalidArgument for an empty/mistyped image or mask, sizes that differ,
  // an empty mask, or a name already added.
  virtual absl::Status AddObject(const BaselineObject& object) = 0;
  // NotFound for an unknown name (or, "sift", no match at all);
  // InvalidArgument for a scene that is not BGR 8UC3.
  virtual absl::StatusOr<BaselineHypothesis> Strongest(const cv::Mat& scene_bgr,
                                                       const std::string& name) = 0;
};

// "backproject", "sift" or "template"; NotFound for other names.
absl::StatusOr<std::unique_ptr<BaselineDetector>> CreateBaselineDetector(const std::string& method);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_BASELINES_H_
