// The problem PoseGraphOptimizer solves, solved with Ceres Solver instead
// (the library Cartographer's pose graph uses): a reference implementation
// for pose_graph_ceres_benchmark, not a part of the daemon.
//
// The problem is the same term by term: one residual block per constraint,
// r = S * e with e the residual of PoseGraphOptimizer::Residual() (SPA
// eq. (1), angle wrapped into (-pi, pi]) and S^T * S = information, so that
// |r|^2 = e^T * information * e = s; the robust loss is ceres::HuberLoss or
// ceres::CauchyLoss of the same scale, which apply rho to s with the
// conventions RobustLoss documents. Ceres' cost is therefore
// 0.5 * sum rho(s), exactly SolveSummary's. The gauge is the same: fixed
// nodes are constant parameter blocks, and node 0 is held fixed when no node
// is.
//
// Pose parameters are (x, y, theta) blocks in R^3 without a manifold: the
// residual wraps the angle, so theta may leave (-pi, pi] during the solve;
// the poses returned are wrapped.
#ifndef SEEKMAP_CORE_POSE_GRAPH_TESTING_CERES_POSE_GRAPH_H_
#define SEEKMAP_CORE_POSE_GRAPH_TESTING_CERES_POSE_GRAPH_H_

#include <string>
#include <vector>

#include "Eigen/Core"
#include "ceres/types.h"
#include "core/common/rigid2.h"
#include "core/pose_graph/pose_graph_optimizer.h"

namespace seekmap::pose_graph::testing {

// Ceres' Levenberg-Marquardt set up like PoseGraphOptimizer's: defaults
// equal PoseGraphOptimizerOptions' (see FromOptimizerOptions for the
// mapping and where the two stopping rules differ).
struct CeresPoseGraphOptions {
  // Solver::Options::max_num_iterations (accepted plus rejected steps, like
  // PoseGraphOptimizerOptions::max_iterations). Default 50.
  int max_iterations = 50;
  // Relative cost decrease below which Ceres stops. Default 1e-6.
  double function_tolerance = 1e-6;
  // Ceres: max-norm of the gradient (R^3 blocks). Default 1e-10.
  double gradient_tolerance = 1e-10;
  // Ceres: stop when |step|_2 <= parameter_tolerance * (|x|_2 +
  // parameter_tolerance), over all free parameters (ours: the largest
  // component of the step, absolute). Default 1e-9.
  double parameter_tolerance = 1e-9;
  // Initial LM damping; Ceres' initial_trust_region_radius = 1 / this (its
  // LM damps with diag(J^T J) / radius, clamped to [1e-6, 1e32] like ours).
  // Default 1e-4.
  double initial_lambda = 1e-4;
  // Backend of SPARSE_NORMAL_CHOLESKY; must be available in the Ceres build
  // (ceres::IsSparseLinearAlgebraLibraryTypeAvailable). Default CX_SPARSE:
  // the fastest of Debian 12's three (SUITE_SPARSE, EIGEN_SPARSE,
  // CX_SPARSE) on the benchmark graphs, single-threaded (see
  // pose_graph_ceres_benchmark's Backend/ cases). Ceres 2.2 drops CXSparse;
  // EIGEN_SPARSE is the next fastest there.
  ceres::SparseLinearAlgebraLibraryType sparse_library = ceres::CX_SPARSE;
  // Analytic Jacobians (SizedCostFunction); false: ceres::AutoDiffCostFunction
  // of the same residual. Default true.
  bool analytic_jacobians = true;
  // Threads for Jacobian evaluation and J^T J; the daemon runs the solver
  // on one worker thread. Default 1.
  int num_threads = 1;

  // The options matching `options` of PoseGraphOptimizer.
  static CeresPoseGraphOptions FromOptimizerOptions(const PoseGraphOptimizerOptions& options);

  // True when every field is in range; otherwise false and, if `error` is
  // not null, a message naming the field.
  bool IsValid(std::string* error) const;
};

struct CeresSolveResult {
  // Final estimates, theta wrapped into (-pi, pi]; index = node id.
  std::vector<Rigid2> poses;
  int iterations = 0;  // Successful plus unsuccessful steps.
  int accepted_steps = 0;
  double initial_cost = 0.0;                // 0.5 * sum rho(s), Ceres' summary.
  double final_cost = 0.0;                  // Same, at `poses`.
  double solve_time_seconds = 0.0;          // Wall time of ceres::Solve().
  double problem_build_time_seconds = 0.0;  // Building the ceres::Problem.
  bool converged = false;                   // Ceres' CONVERGENCE.
  std::string termination;                  // "CONVERGENCE", "NO_CONVERGENCE", ...
  // What Ceres used, e.g. "SPARSE_NORMAL_CHOLESKY (SUITE_SPARSE)".
  std::string linear_solver;
  std::string brief_report;  // ceres::Solver::Summary::BriefReport().
  // FullReport(): among others the time spent in preprocessing, residual
  // and Jacobian evaluation and the linear solver.
  std::string full_report;
};

// sqrt of a symmetric positive semi-definite information matrix: S with
// S^T * S = information. The Cholesky factor (S = L^T) when information is
// positive definite, else from the eigen decomposition, with eigenvalues
// below zero (round-off) taken as 0.
Eigen::Matrix3d SqrtInformation(const Eigen::Matrix3d& information);

// Solves the graph with nodes at `initial` (index = NodeId value) under
// `constraints` with the `fixed` nodes held (node 0 when empty). Aborts on
// invalid options or an unavailable backend (programmer errors);
// constraints must satisfy PoseGraphOptimizer::AddConstraint()'s contract.
CeresSolveResult SolveWithCeres(const std::vector<Rigid2>& initial,
                                const std::vector<Constraint>& constraints,
                                const std::vector<NodeId>& fixed,
                                const CeresPoseGraphOptions& options = {});

}  // namespace seekmap::pose_graph::testing

#endif  // SEEKMAP_CORE_POSE_GRAPH_TESTING_CERES_POSE_GRAPH_H_
