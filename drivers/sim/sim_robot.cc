#include "drivers/sim/sim_robot.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"

namespace seekmap::drivers::sim {
namespace {

absl::Status CheckNonNegative(double value, const char* field) {
  if (!std::isfinite(value) || value < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " must be a finite number >= 0, got ", value));
  }
  return absl::OkStatus();
}

absl::Status CheckPositive(double value, const char* field) {
  if (!std::isfinite(value) || value <= 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " must be a finite number > 0, got ", value));
  }
  return absl::OkStatus();
}

// Moves `value` towards `target` by at most max_change.
double Approach(double value, double target, double max_change) {
  return value + std::clamp(target - value, -max_change, max_change);
}

}  // namespace

sensors::Pose2 Compose(const sensors::Pose2& a, const sensors::Pose2& b) {
  const double c = std::cos(a.theta);
  const double s = std::sin(a.theta);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, WrapAngle(a.theta + b.theta)};
}

double WrapAngle(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

absl::Status OdometryNoiseOptions::Validate() const {
  if (auto s = CheckNonNegative(translation_stddev_m_per_sqrt_m,
                                "odometry_noise.translation_stddev_m_per_sqrt_m");
      !s.ok()) {
    return s;
  }
  if (auto s = CheckNonNegative(rotation_stddev_rad_per_sqrt_rad,
                                "odometry_noise.rotation_stddev_rad_per_sqrt_rad");
      !s.ok()) {
    return s;
  }
  return CheckNonNegative(rotation_stddev_rad_per_sqrt_m,
                          "odometry_noise.rotation_stddev_rad_per_sqrt_m");
}

absl::Status SimRobotOptions::Validate() const {
  if (auto s = CheckPositive(radius_m, "robot.radius_m"); !s.ok()) return s;
  if (auto s = CheckPositive(max_speed_mps, "robot.max_speed_mps"); !s.ok()) return s;
  if (auto s = CheckPositive(max_angular_speed_radps, "robot.max_angular_speed_radps"); !s.ok()) {
    return s;
  }
  if (auto s = CheckPositive(max_acceleration_mps2, "robot.max_acceleration_mps2"); !s.ok()) {
    return s;
  }
  if (auto s =
          CheckPositive(max_angular_acceleration_radps2, "robot.max_angular_acceleration_radps2");
      !s.ok()) {
    return s;
  }
  return odometry_noise.Validate();
}

SimRobot::SimRobot(const World* world, const SimRobotOptions& options, const sensors::Pose2& start,
                   uint64_t seed)
    : world_(world), options_(options), rng_(seed), true_pose_(start), odometry_pose_(start) {
  SEEKMAP_CHECK(world_ != nullptr, "SimRobot: null world");
  SEEKMAP_CHECK_OK(options_.Validate());
  true_pose_.theta = WrapAngle(true_pose_.theta);
  odometry_pose_.theta = true_pose_.theta;
}

void SimRobot::SetCommand(double v_mps, double omega_radps) {
  command_v_mps_ = std::clamp(v_mps, -options_.max_speed_mps, options_.max_speed_mps);
  command_omega_radps_ =
      std::clamp(omega_radps, -options_.max_angular_speed_radps, options_.max_angular_speed_radps);
}

void SimRobot::Step(double dt_s) {
  v_mps_ = Approach(v_mps_, command_v_mps_, options_.max_acceleration_mps2 * dt_s);
  omega_radps_ =
      Approach(omega_radps_, command_omega_radps_, options_.max_angular_acceleration_radps2 * dt_s);
  double translation = v_mps_ * dt_s;
  const double rotation = omega_radps_ * dt_s;

  // Exact unicycle increment would need an arc; the midpoint heading is
  // accurate to O(dt^3) and plenty for 10 ms steps.
  const double heading = true_pose_.theta + 0.5 * rotation;
  const double new_x = true_pose_.x + translation * std::cos(heading);
  const double new_y = true_pose_.y + translation * std::sin(heading);
  collided_ = false;
  if (translation != 0.0) {
    const double clearance_new = world_->ClearanceAtM(new_x, new_y);
    if (clearance_new < options_.radius_m &&
        clearance_new < world_->ClearanceAtM(true_pose_.x, true_pose_.y)) {
      collided_ = true;
      ++collisions_;
      translation = 0.0;
      v_mps_ = 0.0;
    } else {
      true_pose_.x = new_x;
      true_pose_.y = new_y;
    }
  }
  true_pose_.theta = WrapAngle(true_pose_.theta + rotation);
  distance_m_ += std::abs(translation);
  rotation_rad_ += std::abs(rotation);

  // Odometry: the true increments plus noise (see OdometryNoiseOptions).
  const OdometryNoiseOptions& noise = options_.odometry_noise;
  const double abs_t = std::abs(translation);
  const double abs_r = std::abs(rotation);
  double measured_t = translation;
  double measured_r = rotation;
  if (abs_t > 0.0) {
    measured_t += noise.translation_stddev_m_per_sqrt_m * std::sqrt(abs_t) * normal_(rng_);
  }
  const double rotation_variance =
      noise.rotation_stddev_rad_per_sqrt_rad * noise.rotation_stddev_rad_per_sqrt_rad * abs_r +
      noise.rotation_stddev_rad_per_sqrt_m * noise.rotation_stddev_rad_per_sqrt_m * abs_t;
  if (rotation_variance > 0.0) measured_r += std::sqrt(rotation_variance) * normal_(rng_);
  const double odom_heading = odometry_pose_.theta + 0.5 * measured_r;
  odometry_pose_.x += measured_t * std::cos(odom_heading);
  odometry_pose_.y += measured_t * std::sin(odom_heading);
  odometry_pose_.theta = WrapAngle(odometry_pose_.theta + measured_r);
}

}  // namespace seekmap::drivers::sim
