// Test helpers for the scan-driven tests (door detector, graph builder): walls
// as segments and an LMS200-like scan of them (not part of the library).
#ifndef SEEKMAP_CORE_NAVGRAPH_SCAN_TEST_UTIL_H_
#define SEEKMAP_CORE_NAVGRAPH_SCAN_TEST_UTIL_H_

#include <algorithm>
#include <cmath>
#include <vector>

#include "Eigen/Core"
#include "core/common/rigid2.h"
#include "core/sensors/sensor_types.h"

namespace seekmap::navgraph::testing {

struct Segment {
  Eigen::Vector2d a, b;
};

// Adds the outline of the axis-aligned box [x0, x1] x [y0, y1].
inline void AddBox(std::vector<Segment>* s, double x0, double y0, double x1, double y1) {
  s->push_back({{x0, y0}, {x1, y0}});
  s->push_back({{x1, y0}, {x1, y1}});
  s->push_back({{x1, y1}, {x0, y1}});
  s->push_back({{x0, y1}, {x0, y0}});
}

// An LMS200-like scan (181 beams, 8 m) of `walls` from `laser`.
inline sensors::LaserScan Scan(const std::vector<Segment>& walls, const Rigid2& laser) {
  sensors::LaserScan scan;
  scan.angle_min_rad = -M_PI / 2;
  scan.angle_increment_rad = M_PI / 180;
  scan.max_range_m = 8.0;
  for (int i = 0; i < 181; ++i) {
    const double a = laser.theta + scan.angle_min_rad + i * scan.angle_increment_rad;
    const Eigen::Vector2d o = laser.translation(), d(std::cos(a), std::sin(a));
    double best = scan.max_range_m;
    for (const Segment& w : walls) {
      const Eigen::Vector2d e = w.b - w.a;
      const double den = d.x() * (-e.y()) - d.y() * (-e.x());
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d r = w.a - o;
      const double t = (r.x() * (-e.y()) - r.y() * (-e.x())) / den;
      const double u = (d.x() * r.y() - d.y() * r.x()) / den;
      if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
    }
    scan.ranges_m.push_back(static_cast<float>(best));
  }
  return scan;
}

// Calls at(pose) along the straight line from `from` to `to`, heading along
// the motion, every 4 cm (both ends included).
template <typename AtPose>
void DriveStraight(const Eigen::Vector2d& from, const Eigen::Vector2d& to, AtPose at) {
  const Eigen::Vector2d d = to - from;
  const double theta = std::atan2(d.y(), d.x());
  const int steps = static_cast<int>(d.norm() / 0.04);
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Vector2d p = from + d * (static_cast<double>(i) / steps);
    at(Rigid2{p.x(), p.y(), theta});
  }
}

}  // namespace seekmap::navgraph::testing

#endif  // SEEKMAP_CORE_NAVGRAPH_SCAN_TEST_UTIL_H_
