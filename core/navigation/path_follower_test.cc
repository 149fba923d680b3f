#include "core/navigation/path_follower.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace seekmap::navigation {
namespace {

using ::testing::HasSubstr;

// Unicycle kinematics, as a base would move under the command.
void Move(const FollowCommand& c, double dt, sensors::Pose2* p) {
  p->x += c.v_mps * std::cos(p->theta) * dt;
  p->y += c.v_mps * std::sin(p->theta) * dt;
  p->theta += c.omega_radps * dt;
}

Path ThreeLegs() {
  Path path;
  path.waypoints = {{0, 0, {}}, {2, 0, {}}, {2, 2, {}}, {0, 2, {}}};
  return path;
}

// A scan from the robot's centre with one return straight ahead at `range`
// (max range elsewhere).
sensors::LaserScan WallAhead(double range) {
  sensors::LaserScan scan;
  scan.angle_min_rad = -M_PI / 2;
  scan.angle_increment_rad = M_PI / 180;
  scan.max_range_m = 8.0;
  scan.ranges_m.assign(181, 8.0f);
  for (int i = 85; i <= 95; ++i) scan.ranges_m[i] = static_cast<float>(range);
  return scan;
}

TEST(PathFollowerTest, DrivesThePathAndEndsAtTheGoalHeading) {
  PathFollower follower(ThreeLegs(), M_PI / 2, FollowerOptions());
  sensors::Pose2 pose{0.0, 0.0, -M_PI / 2};  // starts facing away from the first leg
  int steps = 0;
  double farthest_off = 0.0;
  for (; steps < 2000 && !follower.arrived(); ++steps) {
    const FollowCommand c = follower.Step(pose, nullptr);
    EXPECT_LE(std::abs(c.v_mps), FollowerOptions().max_speed_mps + 1e-12);
    EXPECT_LE(std::abs(c.omega_radps), FollowerOptions().max_angular_speed_radps + 1e-12);
    EXPECT_GE(c.v_mps, 0.0);
    Move(c, 0.05, &pose);
    // Stays near the polyline of the path (within the square's frame).
    farthest_off = std::max({farthest_off, -pose.x, pose.x - 2.0, -pose.y, pose.y - 2.0});
  }
  ASSERT_TRUE(follower.arrived()) << "after " << steps << " steps at " << pose.x << ", " << pose.y;
  EXPECT_NEAR(pose.x, 0.0, FollowerOptions().goal_tolerance_m);
  EXPECT_NEAR(pose.y, 2.0, FollowerOptions().goal_tolerance_m);
  EXPECT_NEAR(std::remainder(pose.theta - M_PI / 2, 2 * M_PI), 0.0,
              FollowerOptions().goal_heading_tolerance_rad);
  EXPECT_LT(farthest_off, 0.35);
  EXPECT_EQ(follower.Step(pose, nullptr).state, FollowState::kArrived);
  EXPECT_EQ(follower.Step(pose, nullptr).v_mps, 0.0);
}

TEST(PathFollowerTest, StopsForAnObstacleAheadAndGoesOnWhenItIsGone) {
  Path path;
  path.waypoints = {{0, 0, {}}, {3, 0, {}}};
  PathFollower follower(path, std::nullopt, FollowerOptions());
  const sensors::Pose2 pose{0.0, 0.0, 0.0};
  const sensors::LaserScan near = WallAhead(0.4);  // front at 0.25: 0.15 m away
  FollowCommand blocked = follower.Step(pose, &near);
  EXPECT_EQ(blocked.state, FollowState::kBlocked);
  EXPECT_EQ(blocked.v_mps, 0.0);
  EXPECT_NEAR(blocked.obstacle_m, 0.15, 0.01);  // the beams beside the centre are nearer
  const sensors::LaserScan mid = WallAhead(0.8);
  const FollowCommand slowed = follower.Step(pose, &mid);
  EXPECT_EQ(slowed.state, FollowState::kFollowing);
  EXPECT_GT(slowed.v_mps, 0.0);
  const sensors::LaserScan clear = WallAhead(8.0);
  const FollowCommand free = follower.Step(pose, &clear);
  EXPECT_GT(free.v_mps, slowed.v_mps);
  // A return beside the corridor does not stop it, nor a door jamb passing
  // by in the side margin (0.28 m from the centre line, 0.1 m ahead).
  sensors::LaserScan side = WallAhead(8.0);
  side.ranges_m[10] = 0.5f;  // 80 deg right: 0.49 m to the side
  EXPECT_EQ(follower.Step(pose, &side).state, FollowState::kFollowing);
  sensors::LaserScan jamb = WallAhead(8.0);
  jamb.ranges_m[20] = static_cast<float>(std::hypot(0.1, 0.28));  // 70 deg right
  const FollowCommand passing = follower.Step(pose, &jamb);
  EXPECT_EQ(passing.state, FollowState::kFollowing);
  EXPECT_GT(passing.v_mps, 0.0);
}

TEST(FollowerOptionsTest, ValidationNamesTheField) {
  FollowerOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.max_speed_mps = 0.0;
  EXPECT_THAT(std::string(o.Validate().message()), HasSubstr("max_speed_mps"));
  o = FollowerOptions();
  o.slow_distance_m = 0.1;
  EXPECT_THAT(std::string(o.Validate().message()), HasSubstr("slow_distance_m"));
}

}  // namespace
}  // namespace seekmap::navigation
