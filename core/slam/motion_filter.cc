#include "core/slam/motion_filter.h"

#include <cmath>
#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"

namespace seekmap::slam {

bool MotionFilterOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(max_time_s >= 0.0)) return fail(absl::StrCat("max_time_s must be >= 0, got ", max_time_s));
  if (!(max_distance_m >= 0.0)) {
    return fail(absl::StrCat("max_distance_m must be >= 0, got ", max_distance_m));
  }
  if (!(max_angle_rad >= 0.0)) {
    return fail(absl::StrCat("max_angle_rad must be >= 0, got ", max_angle_rad));
  }
  return true;
}

MotionFilter::MotionFilter(const MotionFilterOptions& options) : options_(options) {
  std::string error;
  SEEKMAP_CHECK(options_.IsValid(&error), "%s", error.c_str());
}

bool MotionFilter::IsSimilar(double time_s, const Rigid2& pose) {
  ++num_total_;
  if (num_total_ > 1 && time_s - last_time_s_ <= options_.max_time_s &&
      std::hypot(pose.x - last_pose_.x, pose.y - last_pose_.y) <= options_.max_distance_m &&
      std::abs(NormalizeAngle(pose.theta - last_pose_.theta)) <= options_.max_angle_rad) {
    return true;
  }
  ++num_different_;
  last_time_s_ = time_s;
  last_pose_ = pose;
  return false;
}

}  // namespace seekmap::slam
