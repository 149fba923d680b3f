// An object's position in the map from the bearings under which it was seen
// (and the laser range along them). Pure. Frame: the map frame, metres.
#ifndef SEEKMAP_CORE_SEARCH_TRIANGULATE_H_
#define SEEKMAP_CORE_SEARCH_TRIANGULATE_H_

#include <optional>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"

namespace seekmap::search {

// A sighting's ray: from the camera's position, horizontally at bearing_rad
// (map frame), with the bearing's standard deviation; with the range to what
// was seen (e.g. the laser's along the bearing) when known.
struct BearingRay {
  double x_m = 0.0, y_m = 0.0;
  double bearing_rad = 0.0;
  double bearing_sigma_rad = 0.02;
  std::optional<double> range_m;
  double range_sigma_m = 0.1;
};

struct PositionEstimate {
  double x_m = 0.0, y_m = 0.0;
  // 2x2 covariance, m^2.
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
  int rays = 0;
  // Rays with a range that took part.
  int ranged = 0;
};

// Weighted least squares over the rays: each ray's perpendicular offset
// divided by its bearing error at the point's distance, each range's
// along-ray offset by its range error; the covariance is the inverse of the
// normal matrix (Gauss-Newton, a few iterations from the ranged or the
// two-ray intersection). InvalidArgument when the rays do not fix a point:
// no ray, one ray without range, all rays (nearly) parallel without range
// (naming the largest angle between them), or a point behind a ray.
absl::StatusOr<PositionEstimate> Triangulate(const std::vector<BearingRay>& rays);

}  // namespace seekmap::search

#endif  // SEEKMAP_CORE_SEARCH_TRIANGULATE_H_
