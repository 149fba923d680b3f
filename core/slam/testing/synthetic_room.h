#ifndef SEEKMAP_CORE_SLAM_TESTING_SYNTHETIC_ROOM_H_
#define SEEKMAP_CORE_SLAM_TESTING_SYNTHETIC_ROOM_H_

// Test helpers: a synthetic room of line segments and an ideal laser
// scanner in it. Header-only, deterministic.

#include <cmath>
#include <limits>
#include <vector>

#include "Eigen/Core"
#include "core/common/rigid2.h"
#include "core/sensors/sensor_types.h"
#include "core/slam/probability_grid.h"
#include "core/slam/range_data.h"

namespace seekmap::slam::testing {

struct Segment {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

// An 8 m x 5 m room centred near the origin with an asymmetric box and a
// wall stub inside, so that no pose is ambiguous. Walls are shifted by
// (0.025, 0.025) m onto the centres of 0.05 m cells: walls on cell
// boundaries would make cell lookups of points on them a coin toss.
inline std::vector<Segment> RoomSegments() {
  std::vector<Segment> s;
  auto box = [&s](double x0, double y0, double x1, double y1) {
    s.push_back({{x0, y0}, {x1, y0}});
    s.push_back({{x1, y0}, {x1, y1}});
    s.push_back({{x1, y1}, {x0, y1}});
    s.push_back({{x0, y1}, {x0, y0}});
  };
  box(-4.0, -2.5, 4.0, 2.5);
  box(1.5, 0.8, 2.3, 1.4);
  s.push_back({{-2.0, -2.5}, {-2.0, -1.0}});
  s.push_back({{-3.0, 1.2}, {-1.8, 2.5}});
  for (Segment& segment : s) {
    segment.a += Eigen::Vector2d(0.025, 0.025);
    segment.b += Eigen::Vector2d(0.025, 0.025);
  }
  return s;
}

// Distance along the ray from `p` in direction `d` (unit) to the nearest
// segment, or infinity.
inline double CastRay(const Eigen::Vector2d& p, const Eigen::Vector2d& d,
                      const std::vector<Segment>& segments) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : segments) {
    const Eigen::Vector2d e = s.b - s.a;
    const double denom = d.x() * e.y() - d.y() * e.x();
    if (std::abs(denom) < 1e-12) continue;
    const Eigen::Vector2d w = s.a - p;
    const double t = (w.x() * e.y() - w.y() * e.x()) / denom;
    const double u = (w.x() * d.y() - w.y() * d.x()) / denom;
    if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  return best;
}

// A full-circle scan of `num_beams` beams from `robot_pose` (laser at the
// robot origin), FLASER-like: no return written as 81.83, max 81.9.
inline sensors::LaserScan SimulateScan(const Rigid2& robot_pose,
                                       const std::vector<Segment>& segments, int num_beams = 360,
                                       double timestamp_s = 0.0) {
  sensors::LaserScan scan;
  scan.timestamp_s = timestamp_s;
  scan.angle_min_rad = -M_PI;
  scan.angle_increment_rad = 2.0 * M_PI / num_beams;
  scan.max_range_m = 81.9;
  scan.has_poses = true;
  scan.robot_pose = {robot_pose.x, robot_pose.y, robot_pose.theta};
  scan.laser_pose = scan.robot_pose;
  for (int i = 0; i < num_beams; ++i) {
    const double a = robot_pose.theta + scan.angle_min_rad + i * scan.angle_increment_rad;
    const double r =
        CastRay(robot_pose.translation(), Eigen::Vector2d(std::cos(a), std::sin(a)), segments);
    scan.ranges_m.push_back(std::isfinite(r) ? static_cast<float>(r) : 81.83f);
  }
  return scan;
}

// A probability grid of the room built from scans at a few poses.
inline ProbabilityGrid MakeRoomGrid(double resolution_m = 0.05) {
  ProbabilityGrid grid(resolution_m, Eigen::Vector2f::Zero());
  const RangeDataInserter inserter{RangeDataInserterOptions{}};
  const auto segments = RoomSegments();
  for (int round = 0; round < 8; ++round) {
    for (const Rigid2& pose : {Rigid2{0.0, 0.0, 0.0}, Rigid2{-2.5, 0.5, 0.3},
                               Rigid2{2.5, -1.0, -0.5}, Rigid2{0.5, 1.5, 1.0}}) {
      const RangeData data = ToRangeData(SimulateScan(pose, segments), RangeDataOptions{});
      inserter.Insert(TransformRangeData(data, pose), &grid);
    }
  }
  return grid;
}

}  // namespace seekmap::slam::testing

#endif  // SEEKMAP_CORE_SLAM_TESTING_SYNTHETIC_ROOM_H_
