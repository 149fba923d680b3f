#ifndef SEEKMAP_CORE_SENSORS_SENSOR_TYPES_H_
#define SEEKMAP_CORE_SENSORS_SENSOR_TYPES_H_

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace seekmap::sensors {

// Planar pose in the odometry frame of the source: metres, radians.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

// One 2D laser scan. Beam i points at angle_min_rad + i * angle_increment_rad
// in the laser frame (counter-clockwise positive, 0 = forward).
struct LaserScan {
  // Source time of the scan, seconds (CARMEN: ipc_timestamp).
  double timestamp_s = 0.0;
  // The timestamp exactly as written in the source, so that evaluation
  // output can repeat it byte for byte (relations files key on it).
  std::string timestamp_text;
  double angle_min_rad = 0.0;
  double angle_increment_rad = 0.0;
  // Readings at or above this are "no return".
  double max_range_m = 0.0;
  std::vector<float> ranges_m;
  // Remission values, one per beam, when the source has them (else empty).
  std::vector<float> remissions;
  // Odometry-frame poses at scan time, when the source carries them
  // (FLASER, ROBOTLASER1): the laser's pose and the robot's pose.
  bool has_poses = false;
  Pose2 laser_pose;
  Pose2 robot_pose;
};

// One wheel-odometry reading.
struct OdometryReading {
  double timestamp_s = 0.0;
  std::string timestamp_text;
  Pose2 pose;
  // Translational velocity, m/s, and rotational velocity, rad/s.
  double tv_mps = 0.0;
  double rv_radps = 0.0;
};

using SensorMessage = std::variant<LaserScan, OdometryReading>;

}  // namespace seekmap::sensors

#endif  // SEEKMAP_CORE_SENSORS_SENSOR_TYPES_H_
