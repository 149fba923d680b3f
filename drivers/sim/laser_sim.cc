#include "drivers/sim/laser_sim.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"

namespace seekmap::drivers::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kFieldOfViewDeg = 180.0;

}  // namespace

absl::Status LaserSimOptions::Validate() const {
  if (angular_resolution_deg != 1.0 && angular_resolution_deg != 0.5) {
    return absl::InvalidArgumentError(absl::StrCat(
        "laser.angular_resolution_deg must be 1.0 or 0.5, got ", angular_resolution_deg));
  }
  if (!std::isfinite(max_range_m) || max_range_m <= 0.0 || max_range_m > 80.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("laser.max_range_m must be in (0, 80] metres, got ", max_range_m));
  }
  if (!std::isfinite(range_noise_stddev_m) || range_noise_stddev_m < 0.0 ||
      range_noise_stddev_m > 1.0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "laser.range_noise_stddev_m must be in [0, 1] metres, got ", range_noise_stddev_m));
  }
  if (!std::isfinite(scan_rate_hz) || scan_rate_hz <= 0.0 || scan_rate_hz > 100.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("laser.scan_rate_hz must be in (0, 100], got ", scan_rate_hz));
  }
  if (!std::isfinite(mount_x_m) || !std::isfinite(mount_y_m) || std::abs(mount_x_m) > 2.0 ||
      std::abs(mount_y_m) > 2.0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "laser.mount_x_m / laser.mount_y_m must be within 2 m of the robot centre, got ", mount_x_m,
        ", ", mount_y_m));
  }
  if (!std::isfinite(mount_theta_rad)) {
    return absl::InvalidArgumentError("laser.mount_theta_rad must be finite");
  }
  return absl::OkStatus();
}

LaserSim::LaserSim(const World* world, const LaserSimOptions& options, uint64_t seed)
    : world_(world),
      options_(options),
      num_beams_(static_cast<int>(std::lround(kFieldOfViewDeg / options.angular_resolution_deg)) +
                 1),
      rng_(seed) {
  SEEKMAP_CHECK(world_ != nullptr, "LaserSim: null world");
  SEEKMAP_CHECK_OK(options_.Validate());
}

double LaserSim::angle_min_rad() const { return -0.5 * kFieldOfViewDeg * kDegToRad; }

double LaserSim::angle_increment_rad() const { return options_.angular_resolution_deg * kDegToRad; }

sensors::Pose2 LaserSim::mount() const {
  return {options_.mount_x_m, options_.mount_y_m, options_.mount_theta_rad};
}

void LaserSim::Scan(const sensors::Pose2& laser_pose, sensors::LaserScan* scan) {
  scan->angle_min_rad = angle_min_rad();
  scan->angle_increment_rad = angle_increment_rad();
  scan->max_range_m = options_.max_range_m;
  scan->ranges_m.resize(num_beams_);
  const double max_range = options_.max_range_m;
  for (int i = 0; i < num_beams_; ++i) {
    const double angle = laser_pose.theta + scan->angle_min_rad + i * scan->angle_increment_rad;
    double range = world_->CastRay(laser_pose.x, laser_pose.y, angle, max_range);
    if (range < max_range && options_.range_noise_stddev_m > 0.0) {
      range = std::clamp(range + options_.range_noise_stddev_m * normal_(rng_), 0.0, max_range);
    }
    scan->ranges_m[i] = static_cast<float>(range);
  }
}

}  // namespace seekmap::drivers::sim
