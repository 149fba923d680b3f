#include "core/search/triangulate.h"

#include <algorithm>
#include <cmath>

#include "Eigen/Dense"
#include "absl/strings/str_format.h"

namespace seekmap::search {
namespace {

Eigen::Vector2d Direction(const BearingRay& r) {
  return {std::cos(r.bearing_rad), std::sin(r.bearing_rad)};
}
Eigen::Vector2d Origin(const BearingRay& r) { return {r.x_m, r.y_m}; }

// Minimum range along a ray at which its bearing error is taken (a point
// at the camera would weigh infinitely).
constexpr double kMinDistanceM = 0.1;
// Rays closer than this in direction do not fix a point without a range.
constexpr double kMinAngleRad = 2.0 * M_PI / 180.0;

}  // namespace

absl::StatusOr<PositionEstimate> Triangulate(const std::vector<BearingRay>& rays) {
  if (rays.empty()) return absl::InvalidArgumentError("no ray");
  int ranged = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const BearingRay& r = rays[i];
    if (!std::isfinite(r.x_m) || !std::isfinite(r.y_m) || !std::isfinite(r.bearing_rad) ||
        !(r.bearing_sigma_rad > 0.0) || !std::isfinite(r.bearing_sigma_rad)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("ray %d: position and bearing must be finite, bearing_sigma_rad > 0", i));
    }
    if (r.range_m.has_value()) {
      if (!(*r.range_m > 0.0) || !std::isfinite(*r.range_m) || !(r.range_sigma_m > 0.0)) {
        return absl::InvalidArgumentError(
            absl::StrFormat("ray %d: range_m and range_sigma_m must be positive", i));
      }
      ++ranged;
    }
  }
  // A first point: the mean of the ranged ends, else the intersection of the
  // two rays farthest apart in direction.
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  if (ranged > 0) {
    for (const BearingRay& r : rays) {
      if (r.range_m) p += Origin(r) + *r.range_m * Direction(r);
    }
    p /= ranged;
  } else {
    double widest = 0.0;
    size_t a = 0, b = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
      for (size_t j = i + 1; j < rays.size(); ++j) {
        const double angle =
            std::abs(std::remainder(rays[i].bearing_rad - rays[j].bearing_rad, 2 * M_PI));
        const double spread = std::min(angle, M_PI - angle);
        if (spread > widest) {
          widest = spread;
          a = i;
          b = j;
        }
      }
    }
    if (widest < kMinAngleRad) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%d ray(s) without range%s: they do not fix a point (widest angle between them %.2f "
          "deg, at least %.1f needed)",
          rays.size(), rays.size() == 1 ? "" : " nearly parallel", widest * 180.0 / M_PI,
          kMinAngleRad * 180.0 / M_PI));
    }
    // o_a + s d_a = o_b + t d_b.
    Eigen::Matrix2d m;
    m.col(0) = Direction(rays[a]);
    m.col(1) = -Direction(rays[b]);
    const Eigen::Vector2d st = m.colPivHouseholderQr().solve(Origin(rays[b]) - Origin(rays[a]));
    p = Origin(rays[a]) + st(0) * Direction(rays[a]);
  }
  Eigen::Matrix2d h = Eigen::Matrix2d::Zero();
  for (int iteration = 0; iteration < 8; ++iteration) {
    h.setZero();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    for (const BearingRay& r : rays) {
      const Eigen::Vector2d u = Direction(r);
      const Eigen::Vector2d n(-u.y(), u.x());
      const Eigen::Vector2d delta = p - Origin(r);
      const double along = std::max(u.dot(delta), kMinDistanceM);
      const double sigma = r.bearing_sigma_rad * along;
      const double w = 1.0 / (sigma * sigma);
      h += w * n * n.transpose();
      g += w * n * n.dot(delta);
      if (r.range_m) {
        const double wr = 1.0 / (r.range_sigma_m * r.range_sigma_m);
        h += wr * u * u.transpose();
        g += wr * u * (u.dot(delta) - *r.range_m);
      }
    }
    const Eigen::Vector2d step = -h.ldlt().solve(g);
    if (!step.allFinite()) return absl::InvalidArgumentError("the rays do not fix a point");
    p += step;
    if (step.norm() < 1e-9) break;
  }
  for (size_t i = 0; i < rays.size(); ++i) {
    if (Direction(rays[i]).dot(p - Origin(rays[i])) <= 0.0) {
      return absl::InvalidArgumentError(
          absl::StrFormat("the rays meet at (%.2f, %.2f), behind ray %d: they see different things",
                          p.x(), p.y(), i));
    }
  }
  PositionEstimate out;
  out.x_m = p.x();
  out.y_m = p.y();
  out.covariance = h.inverse();
  out.rays = static_cast<int>(rays.size());
  out.ranged = ranged;
  return out;
}

}  // namespace seekmap::search
