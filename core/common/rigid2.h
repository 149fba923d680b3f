#ifndef SEEKMAP_CORE_COMMON_RIGID2_H_
#define SEEKMAP_CORE_COMMON_RIGID2_H_

#include <cmath>

#include "Eigen/Core"

namespace seekmap {

// Wraps an angle into (-pi, pi].
inline double NormalizeAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

// A rigid transform of the plane: rotation by `theta` (radians, counter-
// clockwise) then translation by (x, y) (metres). As a pose, it maps points
// from the body frame into the parent frame: p_parent = T * p_body.
// Composition reads right to left: (A * B) * p = A * (B * p).
struct Rigid2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;

  static Rigid2 Identity() { return {}; }

  Rigid2 operator*(const Rigid2& o) const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {x + c * o.x - s * o.y, y + s * o.x + c * o.y, NormalizeAngle(theta + o.theta)};
  }
  Rigid2 Inverse() const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {-(c * x + s * y), -(-s * x + c * y), NormalizeAngle(-theta)};
  }
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
  }
  Eigen::Vector2f operator*(const Eigen::Vector2f& p) const {
    const float c = static_cast<float>(std::cos(theta)), s = static_cast<float>(std::sin(theta));
    return {static_cast<float>(x) + c * p.x() - s * p.y(),
            static_cast<float>(y) + s * p.x() + c * p.y()};
  }
  Eigen::Vector2d translation() const { return {x, y}; }
};

// The relative motion from `a` to `b` in a's frame: inv(a) * b.
inline Rigid2 Between(const Rigid2& a, const Rigid2& b) { return a.Inverse() * b; }

}  // namespace seekmap

#endif  // SEEKMAP_CORE_COMMON_RIGID2_H_
