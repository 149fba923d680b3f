#include "core/slam/odometry_buffer.h"

namespace seekmap::slam {
namespace {

Rigid2 ToRigid2(const sensors::Pose2& pose) { return Rigid2{pose.x, pose.y, pose.theta}; }

Rigid2 Interpolate(const Rigid2& a, const Rigid2& b, double t) {
  return Rigid2{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y),
                NormalizeAngle(a.theta + t * NormalizeAngle(b.theta - a.theta))};
}

}  // namespace

void OdometryBuffer::Add(const sensors::OdometryReading& odometry, double last_scan_time_s) {
  if (!readings_.empty() && odometry.timestamp_s < readings_.back().timestamp_s) return;
  readings_.push_back(odometry);
  // Keep what interpolation at the next scan can need.
  while (readings_.size() > 2 && readings_[1].timestamp_s <= last_scan_time_s) {
    readings_.pop_front();
  }
}

std::optional<Rigid2> OdometryBuffer::PoseAt(const sensors::LaserScan& scan) const {
  if (scan.has_poses) return ToRigid2(scan.robot_pose);
  if (readings_.empty()) return std::nullopt;
  const double t = scan.timestamp_s;
  if (t <= readings_.front().timestamp_s) return ToRigid2(readings_.front().pose);
  for (size_t i = 1; i < readings_.size(); ++i) {
    if (readings_[i].timestamp_s >= t) {
      const auto& a = readings_[i - 1];
      const auto& b = readings_[i];
      const double span = b.timestamp_s - a.timestamp_s;
      return Interpolate(ToRigid2(a.pose), ToRigid2(b.pose),
                         span > 0.0 ? (t - a.timestamp_s) / span : 1.0);
    }
  }
  return ToRigid2(readings_.back().pose);
}

}  // namespace seekmap::slam
