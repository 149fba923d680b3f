// A 2D pose-graph optimizer in the style of Sparse Pose Adjustment (SPA):
// K. Konolige, G. Grisetti, R. Kuemmerle, W. Burgard, B. Limketkai,
// R. Vincent, "Efficient Sparse Pose Adjustment for 2D Mapping", IROS 2010.
//
// Nodes are planar poses (trajectory nodes and submap origins); constraints
// are measured relative poses between two nodes with a 3x3 information
// matrix and an optional robust loss. Solve() runs Levenberg-Marquardt on the
// sparse normal equations (Eigen::SimplicialLDLT, AMD ordering) starting from
// the current estimates, so it can be called again after nodes and
// constraints were added (warm start).
//
// Pure: no files, no threads, no I/O. Not thread-safe: one owner calls every
// method (the SLAM thread); copy the poses out for other readers.
#ifndef SEEKMAP_CORE_POSE_GRAPH_POSE_GRAPH_OPTIMIZER_H_
#define SEEKMAP_CORE_POSE_GRAPH_POSE_GRAPH_OPTIMIZER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "core/common/ids.h"
#include "core/common/rigid2.h"

namespace seekmap::pose_graph {

// Identifies a node of one PoseGraphOptimizer. Values are assigned by
// AddNode() densely from 0 in insertion order; they never change.
struct NodeIdTag {};
using NodeId = StrongId<NodeIdTag, int64_t>;

// Identifies a constraint; assigned densely from 0 by AddConstraint().
struct ConstraintIdTag {};
using ConstraintId = StrongId<ConstraintIdTag, int64_t>;

// What a node stands for. The optimizer treats both the same; the kind is
// metadata for the caller (e.g. Cartographer-style graphs connect trajectory
// nodes to submap origins).
enum class NodeKind { kTrajectory, kSubmap };

// Robust loss rho(s) applied to the squared whitened residual
// s = e^T * information * e of one constraint; the cost of the constraint is
// 0.5 * rho(s). Conventions follow Ceres Solver's loss functions.
//   kNone:   rho(s) = s
//   kHuber:  rho(s) = s                          if s <= scale^2
//            rho(s) = 2 * scale * sqrt(s) - scale^2 otherwise
//   kCauchy: rho(s) = scale^2 * log(1 + s / scale^2)
// `scale` is in units of the whitened residual (standard deviations): a
// residual beyond `scale` sigmas is down-weighted.
enum class LossType { kNone, kHuber, kCauchy };
struct RobustLoss {
  LossType type = LossType::kNone;
  double scale = 1.0;  // > 0, in whitened-residual units (sigmas).
};

// A measured relative pose between two nodes.
struct Constraint {
  NodeId from;
  NodeId to;
  // The pose of `to` in the frame of `from`: ideally inv(pose(from)) *
  // pose(to). x, y in metres, theta in radians (any value; wrapped).
  Rigid2 measurement;
  // Information (inverse covariance) of the residual, ordered (x, y, theta),
  // expressed in the frame of `from` like the measurement; units 1/m^2,
  // 1/(m rad), 1/rad^2. Symmetric positive semi-definite.
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
  RobustLoss loss;
};

enum class LinearSolverType {
  // Sparse LDLT of the normal equations (Eigen::SimplicialLDLT, AMD
  // ordering). The solver to use.
  kSparseLdlt,
  // Dense LDLT (Eigen::LDLT) of the same normal matrix. O(n^3): only a
  // baseline for benchmarks and a cross-check for tests.
  kDenseLdlt,
};

struct PoseGraphOptimizerOptions {
  // Upper bound on Levenberg-Marquardt iterations (accepted or rejected
  // steps) per Solve(). Default 50.
  int max_iterations = 50;
  // Stop when an accepted step reduces the cost by less than this fraction
  // of the cost: (old - new) / old < function_tolerance. Default 1e-6
  // (Ceres' default).
  double function_tolerance = 1e-6;
  // Stop when the largest component of the gradient is below this. Default
  // 1e-10 (cost units per metre or radian).
  double gradient_tolerance = 1e-10;
  // Stop when the largest component of a step is below this (metres or
  // radians). Default 1e-9.
  double step_tolerance = 1e-9;
  // Initial Marquardt damping: the normal matrix diagonal is scaled by
  // (1 + lambda). Default 1e-4; adapted per Nielsen's rule afterwards.
  double initial_lambda = 1e-4;
  // Stop (as failure) when damping exceeds this. Default 1e16.
  double max_lambda = 1e16;
  LinearSolverType linear_solver = LinearSolverType::kSparseLdlt;

  // True when every field is in range; otherwise false and, if `error` is
  // not null, a message naming the field.
  bool IsValid(std::string* error) const;
};

enum class TerminationType {
  kFunctionTolerance,  // Relative cost decrease below function_tolerance.
  kGradientTolerance,  // Gradient below gradient_tolerance (also: nothing to do).
  kStepTolerance,      // Step below step_tolerance.
  kMaxIterations,      // Hit max_iterations; estimates are the best found.
  kFailure,            // Damping exceeded max_lambda; estimates unchanged since
                       // the last accepted step.
};

struct SolveSummary {
  int iterations = 0;  // LM iterations, accepted or rejected.
  int accepted_steps = 0;
  double initial_cost = 0.0;        // 0.5 * sum of rho(s) before Solve().
  double final_cost = 0.0;          // Same after Solve().
  double solve_time_seconds = 0.0;  // Wall time of Solve().
  int num_free_nodes = 0;
  int num_constraints = 0;
  TerminationType termination = TerminationType::kGradientTolerance;

  // Converged (any tolerance met) rather than out of iterations or failed.
  bool converged() const {
    return termination != TerminationType::kMaxIterations &&
           termination != TerminationType::kFailure;
  }
  // One line for logs.
  std::string ToString() const;
};

class PoseGraphOptimizer {
 public:
  // Aborts if `options` is not valid (a programmer error: validate options
  // from files with IsValid() first).
  explicit PoseGraphOptimizer(const PoseGraphOptimizerOptions& options = {});
  ~PoseGraphOptimizer();
  PoseGraphOptimizer(const PoseGraphOptimizer&) = delete;
  PoseGraphOptimizer& operator=(const PoseGraphOptimizer&) = delete;
  PoseGraphOptimizer(PoseGraphOptimizer&&) noexcept;
  PoseGraphOptimizer& operator=(PoseGraphOptimizer&&) noexcept;

  // Adds a free node with initial estimate `initial_pose`.
  NodeId AddNode(const Rigid2& initial_pose, NodeKind kind = NodeKind::kTrajectory);

  // Adds a constraint. Aborts on unknown node ids, from == to, a non-finite
  // measurement, a non-symmetric or indefinite information matrix, or a
  // non-positive loss scale (all programmer errors).
  ConstraintId AddConstraint(const Constraint& constraint);

  // A disabled constraint is left out of Cost() and Solve() until enabled
  // again (e.g. a loop closure found inconsistent after a solve). New
  // constraints are enabled.
  void SetEnabled(ConstraintId id, bool enabled);
  bool IsEnabled(ConstraintId id) const;

  // A fixed node keeps its pose during Solve(). If no node is fixed when
  // Solve() runs, node 0 is held fixed for that solve (gauge freedom).
  void SetFixed(NodeId id, bool fixed);
  bool IsFixed(NodeId id) const;

  // Overwrites the current estimate (e.g. to re-seed).
  void SetPose(NodeId id, const Rigid2& pose);
  const Rigid2& pose(NodeId id) const;
  NodeKind kind(NodeId id) const;
  const Constraint& constraint(ConstraintId id) const;

  int num_nodes() const;
  int num_constraints() const;

  // 0.5 * sum over constraints of rho(s) at the current estimates.
  double Cost() const;
  // s = e^T * information * e of one constraint at the current estimates
  // (without the robust loss): e.g. to reject loop closures after a solve.
  double SquaredWhitenedError(ConstraintId id) const;
  // The residual e of one constraint at the current estimates: translation
  // in the frame of `from` (R_from^T (t_to - t_from) - z_t) and the wrapped
  // angle difference (theta_to - theta_from - z_theta in (-pi, pi]); SPA
  // eq. (1).
  Eigen::Vector3d Residual(ConstraintId id) const;

  // Runs Levenberg-Marquardt from the current estimates and leaves the best
  // estimates found in place. Cheap to call again: the sparsity analysis is
  // reused while the graph is unchanged.
  SolveSummary Solve();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

const char* TerminationTypeName(TerminationType type);

}  // namespace seekmap::pose_graph

#endif  // SEEKMAP_CORE_POSE_GRAPH_POSE_GRAPH_OPTIMIZER_H_
