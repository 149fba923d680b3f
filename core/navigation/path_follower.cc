#include "core/navigation/path_follower.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"
#include "core/common/rigid2.h"

namespace seekmap::navigation {
namespace {

absl::Status Positive(double value, const char* field) {
  if (std::isfinite(value) && value > 0.0) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(field, ": must be > 0, got ", value));
}

}  // namespace

std::string_view FollowStateName(FollowState state) {
  switch (state) {
    case FollowState::kFollowing:
      return "following";
    case FollowState::kBlocked:
      return "blocked";
    case FollowState::kArrived:
      return "arrived";
  }
  return "unknown";
}

absl::Status FollowerOptions::Validate() const {
  for (const auto& [value, field] : {std::pair{max_speed_mps, "max_speed_mps"},
                                     {max_angular_speed_radps, "max_angular_speed_radps"},
                                     {waypoint_tolerance_m, "waypoint_tolerance_m"},
                                     {goal_tolerance_m, "goal_tolerance_m"},
                                     {goal_heading_tolerance_rad, "goal_heading_tolerance_rad"},
                                     {turn_in_place_rad, "turn_in_place_rad"},
                                     {heading_gain, "heading_gain"},
                                     {robot_radius_m, "robot_radius_m"},
                                     {stop_distance_m, "stop_distance_m"}}) {
    if (absl::Status s = Positive(value, field); !s.ok()) return s;
  }
  if (!std::isfinite(side_margin_m) || side_margin_m < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("side_margin_m: must be >= 0, got ", side_margin_m));
  }
  if (!(slow_distance_m >= stop_distance_m) || !std::isfinite(slow_distance_m)) {
    return absl::InvalidArgumentError(absl::StrCat("slow_distance_m: must be >= stop_distance_m (",
                                                   stop_distance_m, "), got ", slow_distance_m));
  }
  return absl::OkStatus();
}

PathFollower::PathFollower(Path path, std::optional<double> goal_heading_rad,
                           const FollowerOptions& options)
    : path_(std::move(path)), goal_heading_(goal_heading_rad), options_(options) {
  const absl::Status valid = options_.Validate();
  SEEKMAP_CHECK(valid.ok(), "FollowerOptions: %s", std::string(valid.message()).c_str());
  SEEKMAP_CHECK(!path_.waypoints.empty(), "PathFollower: an empty path");
  next_ = std::min<size_t>(1, path_.waypoints.size() - 1);
}

PathFollower::Ahead PathFollower::ObstacleAhead(const sensors::LaserScan& scan) const {
  // The laser's mount in the robot frame.
  double mx = 0.0, my = 0.0, mt = 0.0;
  if (scan.has_poses) {
    const double dx = scan.laser_pose.x - scan.robot_pose.x;
    const double dy = scan.laser_pose.y - scan.robot_pose.y;
    const double c = std::cos(scan.robot_pose.theta), s = std::sin(scan.robot_pose.theta);
    mx = c * dx + s * dy;
    my = -s * dx + c * dy;
    mt = NormalizeAngle(scan.laser_pose.theta - scan.robot_pose.theta);
  }
  const double r0 = options_.robot_radius_m;
  const double half_width = r0 + options_.side_margin_m;
  Ahead ahead;
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r = scan.ranges_m[i];
    if (!(r > 0.0) || r >= scan.max_range_m) continue;
    const double a = mt + scan.angle_min_rad + i * scan.angle_increment_rad;
    const double x = mx + r * std::cos(a), y = my + r * std::sin(a);
    if (x <= 0.0 || std::abs(y) > half_width) continue;
    // From the round front (at lateral offset y) to the point; beside or
    // inside the body (the laser seeing the robot) is not ahead.
    const double front = std::abs(y) < r0 ? std::sqrt(r0 * r0 - y * y) : 0.0;
    const double d = x - front;
    if (d < 0.0) continue;
    ahead.margin = std::min(ahead.margin, d);
    if (std::abs(y) < r0) ahead.swept = std::min(ahead.swept, d);
  }
  return ahead;
}

FollowCommand PathFollower::Step(const sensors::Pose2& pose, const sensors::LaserScan* scan) {
  FollowCommand out;
  if (arrived_) {
    out.state = FollowState::kArrived;
    out.waypoint = path_.waypoints.size() - 1;
    return out;
  }
  const size_t last = path_.waypoints.size() - 1;
  // Pass the waypoints already within reach (never the goal this way).
  while (next_ < last &&
         std::hypot(path_.waypoints[next_].x_m - pose.x, path_.waypoints[next_].y_m - pose.y) <
             options_.waypoint_tolerance_m) {
    ++next_;
  }
  out.waypoint = next_;
  const Waypoint& target = path_.waypoints[next_];
  const double dx = target.x_m - pose.x, dy = target.y_m - pose.y;
  const double distance = std::hypot(dx, dy);
  if (next_ == last && (at_goal_position_ || distance < options_.goal_tolerance_m)) {
    at_goal_position_ = true;
    // Turn on the spot to the goal heading, then done.
    const double error =
        goal_heading_.has_value() ? NormalizeAngle(*goal_heading_ - pose.theta) : 0.0;
    if (std::abs(error) <= options_.goal_heading_tolerance_rad) {
      arrived_ = true;
      out.state = FollowState::kArrived;
      return out;
    }
    out.omega_radps = std::clamp(options_.heading_gain * error, -options_.max_angular_speed_radps,
                                 options_.max_angular_speed_radps);
    return out;
  }
  const double error = NormalizeAngle(std::atan2(dy, dx) - pose.theta);
  out.omega_radps = std::clamp(options_.heading_gain * error, -options_.max_angular_speed_radps,
                               options_.max_angular_speed_radps);
  if (std::abs(error) > options_.turn_in_place_rad) return out;  // turn first
  double v = options_.max_speed_mps * std::cos(error);
  if (next_ == last) {
    v = std::min(v, options_.max_speed_mps * distance / options_.slow_distance_m + 0.05);
  }
  if (scan != nullptr) {
    const Ahead ahead = ObstacleAhead(*scan);
    if (ahead.swept < options_.stop_distance_m) {
      out.state = FollowState::kBlocked;
      out.obstacle_m = ahead.swept;
      out.v_mps = 0.0;
      return out;
    }
    if (ahead.margin < options_.slow_distance_m) {
      out.obstacle_m = ahead.margin;
      v *= std::clamp((ahead.margin - options_.stop_distance_m) /
                          (options_.slow_distance_m - options_.stop_distance_m),
                      0.25, 1.0);
    }
  }
  out.v_mps = std::max(0.0, v);
  return out;
}

}  // namespace seekmap::navigation
