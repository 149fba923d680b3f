#ifndef SEEKMAP_DRIVERS_SIM_LASER_SIM_H_
#define SEEKMAP_DRIVERS_SIM_LASER_SIM_H_

#include <cstdint>
#include <random>
#include <vector>

#include "absl/status/status.h"
#include "core/sensors/sensor_types.h"
#include "drivers/sim/world.h"

namespace seekmap::drivers::sim {

// A SICK LMS200-like planar laser.
struct LaserSimOptions {
  // Angular resolution, degrees: 1.0 (181 beams) or 0.5 (361 beams) over a
  // 180 degree field of view from -90 deg (right) to +90 deg (left).
  // Default 1.0.
  double angular_resolution_deg = 1.0;
  // Maximum range, metres. A beam that hits nothing within it reads exactly
  // max_range_m ("no return", LaserScan::max_range_m). Default 8.0.
  double max_range_m = 8.0;
  // Standard deviation of the Gaussian noise added to each return, metres;
  // noisy returns are clamped to [0, max_range_m]. Default 0.01.
  double range_noise_stddev_m = 0.01;
  // Scans per second. Default 5.
  double scan_rate_hz = 5.0;
  // Mounting pose on the robot (robot frame: x forward, y left). Default
  // 0.1 m forward, facing forward.
  double mount_x_m = 0.1;
  double mount_y_m = 0.0;
  double mount_theta_rad = 0.0;

  // OK, or InvalidArgument naming the first bad field ("laser.<field>").
  absl::Status Validate() const;
};

// Simulates scans by ray casting in a World.
//
// Thread-safety: not thread-safe (owns a random engine).
class LaserSim {
 public:
  // `world` must outlive the laser; options must be valid (CHECKed).
  LaserSim(const World* world, const LaserSimOptions& options, uint64_t seed);

  int num_beams() const { return num_beams_; }
  double angle_min_rad() const;
  double angle_increment_rad() const;
  const LaserSimOptions& options() const { return options_; }
  sensors::Pose2 mount() const;

  // Fills scan's angles, max range and ranges for a laser at `laser_pose`
  // (world frame); leaves timestamps, remissions and poses alone.
  void Scan(const sensors::Pose2& laser_pose, sensors::LaserScan* scan);

 private:
  const World* world_;
  LaserSimOptions options_;
  int num_beams_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace seekmap::drivers::sim

#endif  // SEEKMAP_DRIVERS_SIM_LASER_SIM_H_
