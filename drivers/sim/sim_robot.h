#ifndef SEEKMAP_DRIVERS_SIM_SIM_ROBOT_H_
#define SEEKMAP_DRIVERS_SIM_SIM_ROBOT_H_

#include <cstdint>
#include <random>
#include <string>

#include "absl/status/status.h"
#include "core/sensors/sensor_types.h"
#include "drivers/sim/world.h"

namespace seekmap::drivers::sim {

// Returns a ∘ b: pose b given in a's frame, expressed in a's parent frame.
sensors::Pose2 Compose(const sensors::Pose2& a, const sensors::Pose2& b);
// Wraps an angle to (-pi, pi].
double WrapAngle(double angle_rad);

// Wheel-odometry error model. Each integration step's measured translation
// and rotation increments get independent zero-mean Gaussian errors whose
// VARIANCE is proportional to the step's true increments (so the standard
// deviation scales with sqrt(increment)): that makes the accumulated error a
// random walk whose statistics do not depend on the time step. Errors are
// never corrected, so the odometry drifts without bound.
struct OdometryNoiseOptions {
  // Standard deviation of the translation error accumulated over 1 m of
  // travel, metres (grows with sqrt(distance)). Default 0.02.
  double translation_stddev_m_per_sqrt_m = 0.02;
  // Standard deviation of the heading error accumulated over 1 rad of
  // rotation, radians. Default 0.03.
  double rotation_stddev_rad_per_sqrt_rad = 0.03;
  // Standard deviation of the heading error accumulated over 1 m of
  // translation, radians. Default 0.01.
  double rotation_stddev_rad_per_sqrt_m = 0.01;

  // OK, or InvalidArgument naming the first bad field ("odometry_noise.<field>").
  absl::Status Validate() const;
};

struct SimRobotOptions {
  // Radius of the round robot's footprint, metres. Default 0.25.
  double radius_m = 0.25;
  // Speed limits: |v| <= max_speed_mps, |omega| <= max_angular_speed_radps.
  double max_speed_mps = 0.5;
  double max_angular_speed_radps = 1.0;
  // Acceleration limits towards the commanded velocities.
  double max_acceleration_mps2 = 0.5;
  double max_angular_acceleration_radps2 = 2.0;
  OdometryNoiseOptions odometry_noise;

  // OK, or InvalidArgument naming the first bad field ("robot.<field>").
  absl::Status Validate() const;
};

// A round differential-drive robot in a World: unicycle kinematics with
// speed and acceleration limits, collision against the world's occupied
// cells using the robot's radius and the world's clearance field, and wheel
// odometry with seeded noise.
//
// Frames: true_pose() is in the world frame; odometry_pose() is in the
// odometry frame, which coincides with the world frame at construction
// (odometry starts at the true start pose) and drifts from it.
//
// Collision: a step whose translation would end where the clearance is below
// radius_m (and lower than the current clearance, so that a robot started too
// close to a wall may still back out) is not carried out: the robot keeps its
// position, applies the rotation (a round robot can always turn in place),
// its translational velocity drops to 0 and collided() is true until the next
// step. Odometry then sees no translation (the wheels are assumed to stop,
// not to slip).
//
// Thread-safety: not thread-safe.
class SimRobot {
 public:
  // `world` must outlive the robot. options must be valid (CHECKed).
  SimRobot(const World* world, const SimRobotOptions& options, const sensors::Pose2& start,
           uint64_t seed);

  // Commanded velocities, m/s and rad/s; clamped to the speed limits.
  void SetCommand(double v_mps, double omega_radps);

  // Advances the robot by dt_s seconds (> 0).
  void Step(double dt_s);

  const sensors::Pose2& true_pose() const { return true_pose_; }
  const sensors::Pose2& odometry_pose() const { return odometry_pose_; }
  double v_mps() const { return v_mps_; }
  double omega_radps() const { return omega_radps_; }
  bool collided() const { return collided_; }
  uint64_t collisions() const { return collisions_; }
  // Distance travelled by the true robot, metres; total |rotation|, radians.
  double distance_travelled_m() const { return distance_m_; }
  double rotation_travelled_rad() const { return rotation_rad_; }
  const SimRobotOptions& options() const { return options_; }

 private:
  const World* world_;
  SimRobotOptions options_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  sensors::Pose2 true_pose_;
  sensors::Pose2 odometry_pose_;
  double command_v_mps_ = 0.0;
  double command_omega_radps_ = 0.0;
  double v_mps_ = 0.0;
  double omega_radps_ = 0.0;
  bool collided_ = false;
  uint64_t collisions_ = 0;
  double distance_m_ = 0.0;
  double rotation_rad_ = 0.0;
};

}  // namespace seekmap::drivers::sim

#endif  // SEEKMAP_DRIVERS_SIM_SIM_ROBOT_H_
