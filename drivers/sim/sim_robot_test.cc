#include "drivers/sim/sim_robot.h"

#include <cmath>
#include <numbers>
#include <vector>

#include "gtest/gtest.h"

namespace seekmap::drivers::sim {
namespace {

using sensors::Pose2;

// 20 x 20 m of free space at 0.05 m (closed by the grid border).
World OpenWorld() { return World("open", 400, 400, 0.05, std::vector<uint8_t>(400 * 400, 0)); }

SimRobotOptions NoiselessOptions() {
  SimRobotOptions options;
  options.odometry_noise.translation_stddev_m_per_sqrt_m = 0.0;
  options.odometry_noise.rotation_stddev_rad_per_sqrt_rad = 0.0;
  options.odometry_noise.rotation_stddev_rad_per_sqrt_m = 0.0;
  return options;
}

void Drive(SimRobot* robot, double v, double omega, double seconds, double dt = 0.01) {
  robot->SetCommand(v, omega);
  const int steps = static_cast<int>(std::lround(seconds / dt));
  for (int i = 0; i < steps; ++i) robot->Step(dt);
}

TEST(ComposeTest, ComposesAndWraps) {
  const Pose2 p = Compose({1.0, 2.0, std::numbers::pi / 2}, {0.1, 0.0, std::numbers::pi});
  EXPECT_NEAR(p.x, 1.0, 1e-12);
  EXPECT_NEAR(p.y, 2.1, 1e-12);
  EXPECT_NEAR(p.theta, -std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(3.0 * std::numbers::pi), std::numbers::pi, 1e-12);
}

TEST(SimRobotTest, StraightLineWithAccelerationAndSpeedLimit) {
  const World world = OpenWorld();
  SimRobot robot(&world, NoiselessOptions(), {10.0, 10.0, 0.0}, 1);
  robot.SetCommand(2.0, 0.0);  // clamped to 0.5 m/s
  robot.Step(0.01);
  EXPECT_NEAR(robot.v_mps(), 0.005, 1e-12);  // 0.5 m/s^2
  Drive(&robot, 2.0, 0.0, 1.99);
  EXPECT_NEAR(robot.v_mps(), 0.5, 1e-12);
  // 1 s accelerating (0.2525 m in 10 ms steps) + 1 s at 0.5 m/s.
  EXPECT_NEAR(robot.true_pose().x, 10.7525, 1e-9);
  EXPECT_NEAR(robot.true_pose().y, 10.0, 1e-12);
  EXPECT_NEAR(robot.distance_travelled_m(), 0.7525, 1e-9);
  // Noiseless odometry equals the truth.
  EXPECT_NEAR(robot.odometry_pose().x, robot.true_pose().x, 1e-12);
  EXPECT_FALSE(robot.collided());
}

TEST(SimRobotTest, TurnsWithAngularLimits) {
  const World world = OpenWorld();
  SimRobot robot(&world, NoiselessOptions(), {10.0, 10.0, 0.0}, 1);
  Drive(&robot, 0.0, 5.0, 2.0);  // clamped to 1 rad/s, 2 rad/s^2
  EXPECT_NEAR(robot.omega_radps(), 1.0, 1e-12);
  // 0.5 s ramp (0.2550 rad in 10 ms steps) + 1.5 s at 1 rad/s.
  EXPECT_NEAR(robot.true_pose().theta, 1.755, 1e-9);
  EXPECT_NEAR(robot.true_pose().x, 10.0, 1e-12);
}

TEST(SimRobotTest, CircleKinematics) {
  const World world = OpenWorld();
  SimRobotOptions options = NoiselessOptions();
  options.max_acceleration_mps2 = 1e6;  // step response: exact circle
  options.max_angular_acceleration_radps2 = 1e6;
  SimRobot robot(&world, options, {10.0, 10.0, 0.0}, 1);
  // Radius 0.4 m; one full turn takes 2 pi / 0.5 s.
  Drive(&robot, 0.2, 0.5, 4.0 * std::numbers::pi, 0.001);
  EXPECT_NEAR(robot.true_pose().x, 10.0, 1e-3);
  EXPECT_NEAR(robot.true_pose().y, 10.0, 1e-3);
  Drive(&robot, 0.2, 0.5, 2.0 * std::numbers::pi, 0.001);  // half a turn more
  EXPECT_NEAR(robot.true_pose().y, 10.8, 1e-3);
}

TEST(SimRobotTest, StopsAtWallsAndBacksOut) {
  const World flat = World::BuiltInFlat();
  // In the hall heading at the solid wall y in [3.3, 3.4] below x = 6.2.
  SimRobot robot(&flat, NoiselessOptions(), {6.2, 4.2, -std::numbers::pi / 2}, 1);
  Drive(&robot, 0.5, 0.0, 5.0);
  EXPECT_GT(robot.collisions(), 0u);
  EXPECT_TRUE(robot.collided());
  EXPECT_EQ(robot.v_mps(), 0.0);
  // The footprint stays out of the wall (clearance field accurate to ~1.5 cm).
  EXPECT_GE(robot.true_pose().y, 3.4 + 0.25 - 0.02);
  EXPECT_LT(robot.true_pose().y, 3.4 + 0.25 + 0.06);
  // Turning in place still works, and so does driving away.
  Drive(&robot, 0.0, 1.0, 1.0);
  EXPECT_FALSE(robot.collided());
  const double y = robot.true_pose().y;
  Drive(&robot, -0.3, 0.0, 1.0);
  EXPECT_FALSE(robot.collided());
  EXPECT_NE(robot.true_pose().y, y);
}

// Drives a fixed figure and returns the odometry position error, metres.
double OdometryError(uint64_t seed, double seconds) {
  static const World world = OpenWorld();
  SimRobot robot(&world, SimRobotOptions(), {10.0, 10.0, 0.0}, seed);
  Drive(&robot, 0.4, 0.3, seconds);
  return std::hypot(robot.odometry_pose().x - robot.true_pose().x,
                    robot.odometry_pose().y - robot.true_pose().y);
}

TEST(SimRobotTest, OdometryNoiseIsSeededAndDrifts) {
  const World world = OpenWorld();
  SimRobot a(&world, SimRobotOptions(), {10.0, 10.0, 0.5}, 7);
  SimRobot b(&world, SimRobotOptions(), {10.0, 10.0, 0.5}, 7);
  SimRobot c(&world, SimRobotOptions(), {10.0, 10.0, 0.5}, 8);
  // Odometry starts at the true start pose.
  EXPECT_EQ(a.odometry_pose().x, 10.0);
  EXPECT_EQ(a.odometry_pose().theta, 0.5);
  for (SimRobot* r : {&a, &b, &c}) Drive(r, 0.4, 0.3, 20.0);
  EXPECT_EQ(a.odometry_pose().x, b.odometry_pose().x);
  EXPECT_EQ(a.odometry_pose().y, b.odometry_pose().y);
  EXPECT_EQ(a.odometry_pose().theta, b.odometry_pose().theta);
  EXPECT_EQ(a.true_pose().x, c.true_pose().x);  // truth is noise-free
  EXPECT_NE(a.odometry_pose().x, c.odometry_pose().x);

  // Drift accumulates: the mean error over seeds grows with the distance.
  double short_error = 0.0;
  double long_error = 0.0;
  constexpr int kSeeds = 16;
  for (int seed = 0; seed < kSeeds; ++seed) {
    short_error += OdometryError(seed, 5.0) / kSeeds;
    long_error += OdometryError(seed, 100.0) / kSeeds;
  }
  EXPECT_GT(short_error, 0.001);
  EXPECT_GT(long_error, 3.0 * short_error);
}

TEST(SimRobotTest, ValidationNamesTheField) {
  SimRobotOptions options;
  options.max_speed_mps = 0.0;
  EXPECT_NE(std::string(options.Validate().message()).find("robot.max_speed_mps"),
            std::string::npos);
  options = SimRobotOptions();
  options.odometry_noise.rotation_stddev_rad_per_sqrt_m = -1.0;
  EXPECT_NE(std::string(options.Validate().message())
                .find("odometry_noise.rotation_stddev_rad_per_sqrt_m"),
            std::string::npos);
  EXPECT_TRUE(SimRobotOptions().Validate().ok());
}

}  // namespace
}  // namespace seekmap::drivers::sim
