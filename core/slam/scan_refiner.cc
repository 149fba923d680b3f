#include "core/slam/scan_refiner.h"

#include <cmath>
#include <cstdlib>

#include "Eigen/Cholesky"
#include "absl/strings/str_cat.h"
#include "core/common/check.h"

namespace seekmap::slam {
namespace {

// Builds J^T J and J^T r of the problem at `pose`; returns the cost
// 0.5 * |r|^2 (the Ceres convention).
double Linearize(const ScanRefinerOptions& options, const Rigid2& prior, const Rigid2& pose,
                 const PointCloud& points, const ProbabilityGrid& grid, Eigen::Matrix3d* jtj,
                 Eigen::Vector3d* jtr) {
  jtj->setZero();
  jtr->setZero();
  const double w = options.occupied_space_weight / std::sqrt(static_cast<double>(points.size()));
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  double cost = 0.0;
  for (const Eigen::Vector2f& p : points) {
    const double px = p.x(), py = p.y();
    const double x = pose.x + c * px - s * py;
    const double y = pose.y + s * px + c * py;
    double dpx, dpy;
    const double probability = InterpolateProbability(grid, x, y, &dpx, &dpy);
    const double r = w * (1.0 - probability);
    // d(x, y)/dtheta = (-s px - c py, c px - s py).
    const Eigen::Vector3d j(-w * dpx, -w * dpy,
                            -w * (dpx * (-s * px - c * py) + dpy * (c * px - s * py)));
    *jtj += j * j.transpose();
    *jtr += j * r;
    cost += r * r;
  }
  const double rx = options.translation_weight * (pose.x - prior.x);
  const double ry = options.translation_weight * (pose.y - prior.y);
  const double rt = options.rotation_weight * NormalizeAngle(pose.theta - prior.theta);
  const double wt2 = options.translation_weight * options.translation_weight;
  (*jtj)(0, 0) += wt2;
  (*jtj)(1, 1) += wt2;
  (*jtj)(2, 2) += options.rotation_weight * options.rotation_weight;
  (*jtr)(0) += options.translation_weight * rx;
  (*jtr)(1) += options.translation_weight * ry;
  (*jtr)(2) += options.rotation_weight * rt;
  cost += rx * rx + ry * ry + rt * rt;
  return 0.5 * cost;
}

double Cost(const ScanRefinerOptions& options, const Rigid2& prior, const Rigid2& pose,
            const PointCloud& points, const ProbabilityGrid& grid) {
  const double w = options.occupied_space_weight / std::sqrt(static_cast<double>(points.size()));
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  double cost = 0.0;
  for (const Eigen::Vector2f& p : points) {
    const double r =
        w * (1.0 - InterpolateProbability(grid, pose.x + c * p.x() - s * p.y(),
                                          pose.y + s * p.x() + c * p.y(), nullptr, nullptr));
    cost += r * r;
  }
  const double rx = options.translation_weight * (pose.x - prior.x);
  const double ry = options.translation_weight * (pose.y - prior.y);
  const double rt = options.rotation_weight * NormalizeAngle(pose.theta - prior.theta);
  return 0.5 * (cost + rx * rx + ry * ry + rt * rt);
}

}  // namespace

bool ScanRefinerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(occupied_space_weight > 0.0)) {
    return fail(absl::StrCat("occupied_space_weight must be > 0, got ", occupied_space_weight));
  }
  if (!(translation_weight >= 0.0)) {
    return fail(absl::StrCat("translation_weight must be >= 0, got ", translation_weight));
  }
  if (!(rotation_weight >= 0.0)) {
    return fail(absl::StrCat("rotation_weight must be >= 0, got ", rotation_weight));
  }
  if (max_num_iterations < 0) {
    return fail(absl::StrCat("max_num_iterations must be >= 0, got ", max_num_iterations));
  }
  if (!(translation_tolerance_m > 0.0) || !(rotation_tolerance_rad > 0.0)) {
    return fail("translation_tolerance_m and rotation_tolerance_rad must be > 0");
  }
  return true;
}

ScanRefiner::ScanRefiner(const ScanRefinerOptions& options) : options_(options) {
  std::string error;
  SEEKMAP_CHECK(options_.IsValid(&error), "%s", error.c_str());
}

Rigid2 ScanRefiner::Refine(const Rigid2& prior, const Rigid2& initial_pose,
                           const PointCloud& points, const ProbabilityGrid& grid,
                           ScanRefinerSummary* summary) const {
  SEEKMAP_CHECK(!points.empty());
  Rigid2 pose = initial_pose;
  Eigen::Matrix3d jtj;
  Eigen::Vector3d jtr;
  double cost = Linearize(options_, prior, pose, points, grid, &jtj, &jtr);
  if (summary != nullptr) summary->initial_cost = cost;
  // Levenberg-Marquardt with Marquardt's diagonal scaling and Nielsen's
  // damping update (Madsen, Nielsen, Tingleff 2004, Sec. 3.2).
  double lambda = 1e-4;
  double nu = 2.0;
  int iteration = 0;
  for (; iteration < options_.max_num_iterations; ++iteration) {
    Eigen::Matrix3d a = jtj;
    a.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-9);
    const Eigen::Vector3d delta = a.ldlt().solve(-jtr);
    const Rigid2 candidate{pose.x + delta.x(), pose.y + delta.y(),
                           NormalizeAngle(pose.theta + delta.z())};
    const double new_cost = Cost(options_, prior, candidate, points, grid);
    const double predicted = -(delta.dot(jtr) + 0.5 * delta.dot(jtj * delta));
    const bool small_step = std::hypot(delta.x(), delta.y()) < options_.translation_tolerance_m &&
                            std::abs(delta.z()) < options_.rotation_tolerance_rad;
    if (new_cost < cost) {
      const double rho = predicted > 0.0 ? (cost - new_cost) / predicted : 1.0;
      pose = candidate;
      cost = Linearize(options_, prior, pose, points, grid, &jtj, &jtr);
      lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      nu = 2.0;
      if (small_step) {
        ++iteration;
        break;
      }
    } else {
      if (small_step) break;
      lambda *= nu;
      nu *= 2.0;
    }
  }
  if (summary != nullptr) {
    summary->num_iterations = iteration;
    summary->final_cost = cost;
    // The regularizers add weight^2 to the diagonal and nothing else.
    summary->occupied_space_hessian = jtj;
    summary->occupied_space_hessian(0, 0) -=
        options_.translation_weight * options_.translation_weight;
    summary->occupied_space_hessian(1, 1) -=
        options_.translation_weight * options_.translation_weight;
    summary->occupied_space_hessian(2, 2) -= options_.rotation_weight * options_.rotation_weight;
  }
  return pose;
}

}  // namespace seekmap::slam
