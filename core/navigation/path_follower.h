// Following a path with a differential-drive base: pure control, the same
// for the simulated base and a real one (the caller sends the command).
#ifndef SEEKMAP_CORE_NAVIGATION_PATH_FOLLOWER_H_
#define SEEKMAP_CORE_NAVIGATION_PATH_FOLLOWER_H_

#include <limits>
#include <optional>
#include <string_view>

#include "absl/status/status.h"
#include "core/navigation/path_planner.h"
#include "core/sensors/sensor_types.h"

namespace seekmap::navigation {

struct FollowerOptions {
  double max_speed_mps = 0.4;
  double max_angular_speed_radps = 0.8;
  // A waypoint counts as passed within this distance (the goal: goal_*).
  double waypoint_tolerance_m = 0.3;
  double goal_tolerance_m = 0.08;
  double goal_heading_tolerance_rad = 0.05;
  // Above this heading error the robot turns on the spot.
  double turn_in_place_rad = 0.5;
  // Angular velocity per radian of heading error.
  double heading_gain = 1.5;
  // Obstacles: a laser return in the corridor the robot sweeps ahead
  // (robot_radius_m to each side) closer than stop_distance_m to its round
  // front stops it; one within side_margin_m more to each side closer than
  // slow_distance_m slows it (in proportion, to a quarter at
  // stop_distance_m). The speed towards the goal also falls off within
  // slow_distance_m of it.
  double robot_radius_m = 0.25;
  double side_margin_m = 0.05;
  double stop_distance_m = 0.25;
  double slow_distance_m = 0.8;

  // OK, or InvalidArgument naming the first bad field.
  absl::Status Validate() const;
};

enum class FollowState { kFollowing, kBlocked, kArrived };
std::string_view FollowStateName(FollowState state);

struct FollowCommand {
  double v_mps = 0.0;
  double omega_radps = 0.0;
  FollowState state = FollowState::kFollowing;
  // The waypoint being driven to (index into the path).
  size_t waypoint = 0;
  // Blocked or slowed: distance from the robot's front to the obstacle.
  double obstacle_m = 0.0;
};

// Drives along a Path waypoint by waypoint (turn towards the next, then
// drive while steering), stops for obstacles seen by the laser, and at the
// end turns to the goal heading if one is given.
//
// Thread-compatible.
class PathFollower {
 public:
  // options must be valid (CHECKed); path has at least one waypoint.
  PathFollower(Path path, std::optional<double> goal_heading_rad, const FollowerOptions& options);

  // The command for the robot at `pose` (map frame) with its newest scan
  // (null: none; its beams are taken in the laser frame, mounted as
  // laser_pose relative to robot_pose when the scan carries poses, else at
  // the robot's centre).
  FollowCommand Step(const sensors::Pose2& pose, const sensors::LaserScan* scan);

  const Path& path() const { return path_; }
  bool arrived() const { return arrived_; }

 private:
  // Distances from the robot's front to the nearest return ahead in the
  // swept corridor and in the corridor with the side margins (infinity
  // when none).
  struct Ahead {
    double swept = std::numeric_limits<double>::infinity();
    double margin = std::numeric_limits<double>::infinity();
  };
  Ahead ObstacleAhead(const sensors::LaserScan& scan) const;

  Path path_;
  std::optional<double> goal_heading_;
  FollowerOptions options_;
  size_t next_ = 1;
  bool at_goal_position_ = false;
  bool arrived_ = false;
};

}  // namespace seekmap::navigation

#endif  // SEEKMAP_CORE_NAVIGATION_PATH_FOLLOWER_H_
