#ifndef SEEKMAP_CORE_SLAM_MOTION_FILTER_H_
#define SEEKMAP_CORE_SLAM_MOTION_FILTER_H_

#include <string>

#include "core/common/rigid2.h"

namespace seekmap::slam {

// Cartographer's motion filter (Hess et al. 2016, Sec. IV-B: a scan is only
// inserted when the robot moved enough).
struct MotionFilterOptions {
  // Insert when more time than this passed since the last insertion.
  double max_time_s = 5.0;
  // ... or the robot moved farther than this (Cartographer: 0.2 m).
  double max_distance_m = 0.2;
  // ... or turned by more than this (Cartographer: 1 deg).
  double max_angle_rad = 1.0 * M_PI / 180.0;

  bool IsValid(std::string* error) const;
};

class MotionFilter {
 public:
  explicit MotionFilter(const MotionFilterOptions& options);

  // True if (time_s, pose) is too close to the last pose that was not
  // similar, i.e. the scan should not be inserted; false otherwise, in which
  // case (time_s, pose) becomes the new reference. The first call returns
  // false.
  bool IsSimilar(double time_s, const Rigid2& pose);

  int num_total() const { return num_total_; }
  int num_different() const { return num_different_; }

 private:
  MotionFilterOptions options_;
  int num_total_ = 0;
  int num_different_ = 0;
  double last_time_s_ = 0.0;
  Rigid2 last_pose_;
};

}  // namespace seekmap::slam

#endif  // SEEKMAP_CORE_SLAM_MOTION_FILTER_H_
