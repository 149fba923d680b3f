// Several descriptor sets per object ("rfch+", docs/vision-eval.md): an
// object is searched with one RFCH model per (training-scale group,
// descriptor set). Per group the vote matrices of its set models are
// combined, each divided by its model's self vote so that sets of
// different ranges weigh alike (a group of one model is taken as it is),
// and the group whose combination has the strongest window wins. The
// evaluation tool and the daemon both search this way.
#ifndef SEEKMAP_CORE_VISION_MULTI_SET_DETECTOR_H_
#define SEEKMAP_CORE_VISION_MULTI_SET_DETECTOR_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/vision/rfch.h"
#include "core/vision/rfch_detector.h"
#include "opencv2/core.hpp"

namespace seekmap::vision {

// How a group's set votes v_k (self votes s_k; s_k = 1 when the group has
// one model or s_k <= 0) combine, with n models in the group.
enum class SetCombination {
  kSum,   // sum_k v_k / s_k (seekmap-eval's scores)
  kMean,  // sum_k v_k / (s_k n), and the threshold sum_k t_k / (s_k n) (the daemon)
};

struct MultiSetDetection {
  std::string name;
  int group = -1;    // the winning group, -1 when no window scored
  VoteMatrix votes;  // its combined votes (empty when group is -1)
  Hypothesis strongest{0, 0, -1e300};
  double threshold = 0;  // its combined threshold (sum_k t_k / (s_k n) for kMean, / s_k for kSum)
};

class MultiSetDetector {
 public:
  MultiSetDetector(const DetectorOptions& options, SetCombination combination);
  MultiSetDetector(const MultiSetDetector&) = delete;
  MultiSetDetector& operator=(const MultiSetDetector&) = delete;

  // groups[g][k]: the model of descriptor set k trained at scale group g
  // (no groups: the object is never found, group -1). InvalidArgument for a
  // duplicate name, an empty group or options the models cannot be searched
  // with.
  absl::Status AddObject(const std::string& name, std::vector<std::vector<ObjectModel>> groups);

  // The objects in `names` searched together (descriptor images computed
  // once per descriptor set, RfchDetector::Detect), in the order of names.
  // NotFound for an unknown name.
  absl::StatusOr<std::vector<MultiSetDetection>> Detect(const cv::Mat& scene_bgr,
                                                        const std::vector<std::string>& names,
                                                        int num_threads = 1) const;

 private:
  SetCombination combination_;
  RfchDetector detector_;
  // Per object: per group, the keys of its models in detector_.
  std::map<std::string, std::vector<std::vector<std::string>>> keys_;
};

}  // namespace seekmap::vision

#endif  // SEEKMAP_CORE_VISION_MULTI_SET_DETECTOR_H_
