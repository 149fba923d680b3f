#include "core/pose_graph/testing/ceres_pose_graph.h"

#include <array>
#include <chrono>
#include <cmath>

#include "Eigen/Cholesky"
#include "Eigen/Eigenvalues"
#include "absl/strings/str_cat.h"
#include "ceres/autodiff_cost_function.h"
#include "ceres/loss_function.h"
#include "ceres/problem.h"
#include "ceres/sized_cost_function.h"
#include "ceres/solver.h"
#include "core/common/check.h"

namespace seekmap::pose_graph::testing {
namespace {

// Wraps into (-pi, pi] like NormalizeAngle(), for doubles and ceres::Jets.
template <typename T>
T WrapAngle(const T& angle) {
  using std::ceil;
  return angle - 2.0 * M_PI * ceil((angle - M_PI) / (2.0 * M_PI));
}

// S * e(a, b) with e of PoseGraphOptimizer::Residual(), for AutoDiff.
class RelativePoseResidual {
 public:
  RelativePoseResidual(const Rigid2& measurement, const Eigen::Matrix3d& sqrt_information)
      : z_(measurement), sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* a, const T* b, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(a[2]), s = sin(a[2]);
    const T dx = b[0] - a[0], dy = b[1] - a[1];
    const T e[3] = {c * dx + s * dy - z_.x, -s * dx + c * dy - z_.y,
                    WrapAngle(T(b[2] - a[2] - z_.theta))};
    for (int i = 0; i < 3; ++i) {
      residual[i] = sqrt_information_(i, 0) * e[0] + sqrt_information_(i, 1) * e[1] +
                    sqrt_information_(i, 2) * e[2];
    }
    return true;
  }

 private:
  Rigid2 z_;
  Eigen::Matrix3d sqrt_information_;
};

// The same residual with the Jacobians of PoseGraphOptimizer's
// ComputeResidualAndJacobians() (SPA eq. (1)), premultiplied by S.
class RelativePoseCost final : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  RelativePoseCost(const Rigid2& measurement, const Eigen::Matrix3d& sqrt_information)
      : z_(measurement), sqrt_information_(sqrt_information) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* a = parameters[0];
    const double* b = parameters[1];
    const double c = std::cos(a[2]), s = std::sin(a[2]);
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    const Eigen::Vector3d e(c * dx + s * dy - z_.x, -s * dx + c * dy - z_.y,
                            NormalizeAngle(b[2] - a[2] - z_.theta));
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = sqrt_information_ * e;
    if (jacobians == nullptr) return true;
    // Ceres' Jacobians are row-major: d residual_i / d parameter_j.
    using RowMajor3d = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
    if (jacobians[0] != nullptr) {
      Eigen::Matrix3d ja;
      ja << -c, -s, -s * dx + c * dy,  //
          s, -c, -c * dx - s * dy,     //
          0.0, 0.0, -1.0;
      Eigen::Map<RowMajor3d> d_a(jacobians[0]);
      d_a = sqrt_information_ * ja;
    }
    if (jacobians[1] != nullptr) {
      Eigen::Matrix3d jb;
      jb << c, s, 0.0,  //
          -s, c, 0.0,   //
          0.0, 0.0, 1.0;
      Eigen::Map<RowMajor3d> d_b(jacobians[1]);
      d_b = sqrt_information_ * jb;
    }
    return true;
  }

 private:
  Rigid2 z_;
  Eigen::Matrix3d sqrt_information_;
};

// nullptr (squared loss) or a loss the problem takes ownership of.
ceres::LossFunction* MakeLoss(const RobustLoss& loss) {
  switch (loss.type) {
    case LossType::kNone:
      return nullptr;
    case LossType::kHuber:
      return new ceres::HuberLoss(loss.scale);
    case LossType::kCauchy:
      return new ceres::CauchyLoss(loss.scale);
  }
  SEEKMAP_CHECK(false, "unknown loss type %d", static_cast<int>(loss.type));
}

}  // namespace

CeresPoseGraphOptions CeresPoseGraphOptions::FromOptimizerOptions(
    const PoseGraphOptimizerOptions& options) {
  CeresPoseGraphOptions o;
  o.max_iterations = options.max_iterations;
  o.function_tolerance = options.function_tolerance;
  o.gradient_tolerance = options.gradient_tolerance;
  o.parameter_tolerance = options.step_tolerance;
  o.initial_lambda = options.initial_lambda;
  return o;
}

bool CeresPoseGraphOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(function_tolerance >= 0.0)) return fail("function_tolerance must be >= 0");
  if (!(gradient_tolerance >= 0.0)) return fail("gradient_tolerance must be >= 0");
  if (!(parameter_tolerance >= 0.0)) return fail("parameter_tolerance must be >= 0");
  if (!(initial_lambda > 0.0) || !std::isfinite(initial_lambda)) {
    return fail("initial_lambda must be finite and > 0");
  }
  if (!ceres::IsSparseLinearAlgebraLibraryTypeAvailable(sparse_library)) {
    return fail("sparse_library is not available in this Ceres build");
  }
  if (num_threads < 1) return fail("num_threads must be >= 1");
  return true;
}

Eigen::Matrix3d SqrtInformation(const Eigen::Matrix3d& information) {
  const Eigen::LLT<Eigen::Matrix3d> llt(information);
  if (llt.info() == Eigen::Success) {
    const Eigen::Matrix3d l = llt.matrixL();
    // A factor with a tiny pivot is as good as singular: use the
    // eigen decomposition, which keeps the well-determined directions exact.
    if (l.diagonal().minCoeff() > 1e-6 * l.diagonal().maxCoeff()) return l.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(information);
  const Eigen::Vector3d sqrt_values = eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return sqrt_values.asDiagonal() * eigen.eigenvectors().transpose();
}

CeresSolveResult SolveWithCeres(const std::vector<Rigid2>& initial,
                                const std::vector<Constraint>& constraints,
                                const std::vector<NodeId>& fixed,
                                const CeresPoseGraphOptions& options) {
  std::string error;
  SEEKMAP_CHECK(options.IsValid(&error), "CeresPoseGraphOptions: %s", error.c_str());
  const auto build_start = std::chrono::steady_clock::now();
  const int n = static_cast<int>(initial.size());
  std::vector<std::array<double, 3>> parameters(n);
  ceres::Problem problem;
  for (int i = 0; i < n; ++i) {
    parameters[i] = {initial[i].x, initial[i].y, NormalizeAngle(initial[i].theta)};
    problem.AddParameterBlock(parameters[i].data(), 3);
  }
  for (const Constraint& c : constraints) {
    SEEKMAP_CHECK(c.from.value >= 0 && c.from.value < n && c.to.value >= 0 && c.to.value < n,
                  "unknown node id");
    const Eigen::Matrix3d sqrt_information = SqrtInformation(c.information);
    ceres::CostFunction* cost =
        options.analytic_jacobians ? static_cast<ceres::CostFunction*>(
                                         new RelativePoseCost(c.measurement, sqrt_information))
                                   : new ceres::AutoDiffCostFunction<RelativePoseResidual, 3, 3, 3>(
                                         new RelativePoseResidual(c.measurement, sqrt_information));
    problem.AddResidualBlock(cost, MakeLoss(c.loss), parameters[c.from.value].data(),
                             parameters[c.to.value].data());
  }
  // Gauge: with no fixed node, node 0 is held fixed (as PoseGraphOptimizer).
  if (fixed.empty() && n > 0) problem.SetParameterBlockConstant(parameters[0].data());
  for (NodeId id : fixed) {
    SEEKMAP_CHECK(id.value >= 0 && id.value < n, "unknown fixed node id");
    problem.SetParameterBlockConstant(parameters[id.value].data());
  }

  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.sparse_linear_algebra_library_type = options.sparse_library;
  solver_options.num_threads = options.num_threads;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.initial_trust_region_radius = 1.0 / options.initial_lambda;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  CeresSolveResult result;
  result.problem_build_time_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count();

  ceres::Solver::Summary summary;
  const auto solve_start = std::chrono::steady_clock::now();
  ceres::Solve(solver_options, &problem, &summary);
  result.solve_time_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_start).count();

  result.poses.resize(n);
  for (int i = 0; i < n; ++i) {
    result.poses[i] = {parameters[i][0], parameters[i][1], NormalizeAngle(parameters[i][2])};
  }
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  result.accepted_steps = summary.num_successful_steps;
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.termination = ceres::TerminationTypeToString(summary.termination_type);
  result.linear_solver = absl::StrCat(
      ceres::LinearSolverTypeToString(summary.linear_solver_type_used), " (",
      ceres::SparseLinearAlgebraLibraryTypeToString(summary.sparse_linear_algebra_library_type),
      ")");
  result.brief_report = summary.BriefReport();
  result.full_report = summary.FullReport();
  return result;
}

}  // namespace seekmap::pose_graph::testing
