#ifndef SEEKMAP_CORE_SLAM_ODOMETRY_BUFFER_H_
#define SEEKMAP_CORE_SLAM_ODOMETRY_BUFFER_H_

#include <deque>
#include <optional>

#include "core/common/rigid2.h"
#include "core/sensors/sensor_types.h"

namespace seekmap::slam {

// Wheel odometry between scans, for the motion prior of scan matching:
// the robot's odometry pose at a scan's time, interpolated between the two
// readings around it. Scans that carry their own robot pose (FLASER,
// ROBOTLASER) use it instead.
class OdometryBuffer {
 public:
  // Readings older than the newest one are dropped; readings no scan after
  // `last_scan_time_s` can need are forgotten.
  void Add(const sensors::OdometryReading& odometry, double last_scan_time_s);
  // nullopt when the scan has no pose and no reading arrived yet; clamped to
  // the first/last reading outside their span.
  std::optional<Rigid2> PoseAt(const sensors::LaserScan& scan) const;

 private:
  std::deque<sensors::OdometryReading> readings_;
};

}  // namespace seekmap::slam

#endif  // SEEKMAP_CORE_SLAM_ODOMETRY_BUFFER_H_
