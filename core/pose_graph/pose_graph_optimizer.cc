#include "core/pose_graph/pose_graph_optimizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "Eigen/Dense"
#include "Eigen/Eigenvalues"
#include "Eigen/SparseCholesky"
#include "Eigen/SparseCore"
#include "absl/strings/str_format.h"
#include "core/common/check.h"

namespace seekmap::pose_graph {
namespace {

// Lower bound of the Marquardt scaling of a diagonal entry, so that nodes
// whose normal-matrix diagonal is zero (unconstrained) stay solvable.
constexpr double kMinDiagonal = 1e-6;
constexpr double kMaxDiagonal = 1e32;

// rho(s) and rho'(s) of RobustLoss (Ceres' conventions).
double Rho(const RobustLoss& loss, double s, double* derivative) {
  switch (loss.type) {
    case LossType::kNone:
      *derivative = 1.0;
      return s;
    case LossType::kHuber: {
      const double b = loss.scale * loss.scale;
      if (s <= b) {
        *derivative = 1.0;
        return s;
      }
      const double r = std::sqrt(s);
      *derivative = loss.scale / r;
      return 2.0 * loss.scale * r - b;
    }
    case LossType::kCauchy: {
      const double b = loss.scale * loss.scale;
      const double x = 1.0 + s / b;
      *derivative = 1.0 / x;
      return b * std::log(x);
    }
  }
  SEEKMAP_CHECK(false, "unknown loss type %d", static_cast<int>(loss.type));
}

// SPA eq. (1): e = h(x_i, x_j) - z with h the pose of j in the frame of i;
// the angle part is wrapped into (-pi, pi] so that measurements and
// estimates on either side of +-pi compare correctly.
Eigen::Vector3d ComputeResidual(const Rigid2& pi, const Rigid2& pj, const Rigid2& z) {
  const double c = std::cos(pi.theta), s = std::sin(pi.theta);
  const double dx = pj.x - pi.x, dy = pj.y - pi.y;
  return {c * dx + s * dy - z.x, -s * dx + c * dy - z.y,
          NormalizeAngle(pj.theta - pi.theta - z.theta)};
}

// Residual and its Jacobians with respect to (x, y, theta) of i and j.
Eigen::Vector3d ComputeResidualAndJacobians(const Rigid2& pi, const Rigid2& pj, const Rigid2& z,
                                            Eigen::Matrix3d* ji, Eigen::Matrix3d* jj) {
  const double c = std::cos(pi.theta), s = std::sin(pi.theta);
  const double dx = pj.x - pi.x, dy = pj.y - pi.y;
  *ji << -c, -s, -s * dx + c * dy,  //
      s, -c, -c * dx - s * dy,      //
      0.0, 0.0, -1.0;
  *jj << c, s, 0.0,  //
      -s, c, 0.0,    //
      0.0, 0.0, 1.0;
  return {c * dx + s * dy - z.x, -s * dx + c * dy - z.y,
          NormalizeAngle(pj.theta - pi.theta - z.theta)};
}

// Fill-reducing ordering for SimplicialLDLT that runs approximate minimum
// degree (Amestoy, Davis, Duff 1996) on the pattern of 3x3 blocks rather
// than on scalars and expands the result: the same fill for block-dense
// matrices at about 1/9 of the ordering cost. `SimplicialLDLT` hands it the
// full symmetric pattern.
struct BlockAmdOrdering {
  template <typename MatrixType>
  void operator()(const MatrixType& mat,
                  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>& perm) {
    constexpr int kBlock = 3;
    const int n = static_cast<int>(mat.cols());
    const int nb = n / kBlock;
    Eigen::SparseMatrix<double, Eigen::ColMajor, int> blocks(nb, nb);
    std::vector<int> outer(nb + 1, 0);
    std::vector<int> inner;
    inner.reserve(mat.nonZeros() / (kBlock * kBlock) + nb);
    std::vector<int> seen_in_column(nb, -1);
    for (int b = 0; b < nb; ++b) {
      // Blocks are dense, so column kBlock * b lists every block row of
      // block column b.
      for (typename MatrixType::InnerIterator it(mat, kBlock * b); it; ++it) {
        const int row_block = static_cast<int>(it.row()) / kBlock;
        if (seen_in_column[row_block] == b) continue;
        seen_in_column[row_block] = b;
        inner.push_back(row_block);
      }
      outer[b + 1] = static_cast<int>(inner.size());
      std::sort(inner.begin() + outer[b], inner.end());
    }
    blocks.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
    std::copy(outer.begin(), outer.end(), blocks.outerIndexPtr());
    std::copy(inner.begin(), inner.end(), blocks.innerIndexPtr());
    std::fill(blocks.valuePtr(), blocks.valuePtr() + inner.size(), 1.0);
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> block_perm;
    Eigen::AMDOrdering<int>()(blocks, block_perm);
    perm.resize(n);
    for (int b = 0; b < nb; ++b) {
      for (int k = 0; k < kBlock; ++k) {
        perm.indices()[kBlock * b + k] = kBlock * block_perm.indices()[b] + k;
      }
    }
  }
};

}  // namespace

bool PoseGraphOptimizerOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(function_tolerance >= 0.0)) return fail("function_tolerance must be >= 0");
  if (!(gradient_tolerance >= 0.0)) return fail("gradient_tolerance must be >= 0");
  if (!(step_tolerance >= 0.0)) return fail("step_tolerance must be >= 0");
  if (!(initial_lambda > 0.0) || !std::isfinite(initial_lambda)) {
    return fail("initial_lambda must be finite and > 0");
  }
  if (!(max_lambda > initial_lambda)) return fail("max_lambda must be > initial_lambda");
  return true;
}

const char* TerminationTypeName(TerminationType type) {
  switch (type) {
    case TerminationType::kFunctionTolerance:
      return "function_tolerance";
    case TerminationType::kGradientTolerance:
      return "gradient_tolerance";
    case TerminationType::kStepTolerance:
      return "step_tolerance";
    case TerminationType::kMaxIterations:
      return "max_iterations";
    case TerminationType::kFailure:
      return "failure";
  }
  return "unknown";
}

std::string SolveSummary::ToString() const {
  return absl::StrFormat(
      "iterations %d (accepted %d), cost %.6g -> %.6g, %.3f ms, %d free nodes, %d constraints, "
      "termination %s",
      iterations, accepted_steps, initial_cost, final_cost, solve_time_seconds * 1e3,
      num_free_nodes, num_constraints, TerminationTypeName(termination));
}

struct PoseGraphOptimizer::Impl {
  using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  explicit Impl(const PoseGraphOptimizerOptions& o) : options(o) {}

  // Builds the block-sparse pattern of the lower triangle of the normal
  // matrix (3x3 blocks, one block row/column per free node) and the symbolic
  // factorization. Runs only when nodes, constraints or fixed flags changed.
  void BuildStructureIfDirty();
  // Fills the normal matrix H (undamped), the gradient and returns the cost,
  // all at the current estimates. Requires a current structure.
  double Linearize(Eigen::VectorXd* gradient);
  double ComputeCost() const;
  // Index into H's values of entry (row 3a + r, column 3b + c), a >= b,
  // where `offdiag_pos` is the position of block row a in the block column
  // b's list of off-diagonal blocks (ignored when a == b).
  int ValueIndex(int a, int b, int offdiag_pos, int r, int c) const {
    const int start = col_start[3 * b + c];
    if (a == b) return start + (r - c);
    return start + (3 - c) + 3 * offdiag_pos + r;
  }

  PoseGraphOptimizerOptions options;
  std::vector<Rigid2> poses;
  std::vector<NodeKind> kinds;
  std::vector<uint8_t> fixed;
  int num_fixed = 0;
  std::vector<Constraint> constraints;
  std::vector<uint8_t> enabled;  // per constraint

  // Structure cache.
  bool structure_dirty = true;
  std::vector<int> var_block;  // Node -> block index, -1 when fixed.
  int num_blocks = 0;
  std::vector<int> col_start;       // CSC outer index of H (lower).
  std::vector<int> constraint_pos;  // Off-diagonal position per constraint.
  SparseMatrix h;
  std::vector<double> h_diagonal;  // Undamped diagonal of H.
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, BlockAmdOrdering> ldlt;
};

void PoseGraphOptimizer::Impl::BuildStructureIfDirty() {
  if (!structure_dirty) return;
  const int n = static_cast<int>(poses.size());
  var_block.assign(n, -1);
  num_blocks = 0;
  for (int i = 0; i < n; ++i) {
    // Gauge: with no fixed node, node 0 is held fixed.
    const bool is_fixed = fixed[i] != 0 || (num_fixed == 0 && i == 0);
    if (!is_fixed) var_block[i] = num_blocks++;
  }
  std::vector<std::vector<int>> lower_rows(num_blocks);
  for (size_t k = 0; k < constraints.size(); ++k) {
    if (!enabled[k]) continue;
    const Constraint& c = constraints[k];
    const int vi = var_block[c.from.value], vj = var_block[c.to.value];
    if (vi < 0 || vj < 0) continue;
    lower_rows[std::min(vi, vj)].push_back(std::max(vi, vj));
  }
  for (auto& rows : lower_rows) {
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  }
  const int dim = 3 * num_blocks;
  col_start.assign(dim + 1, 0);
  for (int b = 0; b < num_blocks; ++b) {
    for (int c = 0; c < 3; ++c) {
      col_start[3 * b + c + 1] =
          col_start[3 * b + c] + (3 - c) + 3 * static_cast<int>(lower_rows[b].size());
    }
  }
  const int nnz = col_start[dim];
  h.resize(dim, dim);
  h.resizeNonZeros(nnz);
  std::copy(col_start.begin(), col_start.end(), h.outerIndexPtr());
  int* inner = h.innerIndexPtr();
  for (int b = 0; b < num_blocks; ++b) {
    for (int c = 0; c < 3; ++c) {
      int k = col_start[3 * b + c];
      for (int r = c; r < 3; ++r) inner[k++] = 3 * b + r;
      for (int a : lower_rows[b]) {
        for (int r = 0; r < 3; ++r) inner[k++] = 3 * a + r;
      }
    }
  }
  std::fill(h.valuePtr(), h.valuePtr() + nnz, 0.0);
  constraint_pos.assign(constraints.size(), -1);
  for (size_t k = 0; k < constraints.size(); ++k) {
    const int vi = var_block[constraints[k].from.value], vj = var_block[constraints[k].to.value];
    if (vi < 0 || vj < 0 || !enabled[k]) continue;
    const auto& rows = lower_rows[std::min(vi, vj)];
    constraint_pos[k] = static_cast<int>(
        std::lower_bound(rows.begin(), rows.end(), std::max(vi, vj)) - rows.begin());
  }
  h_diagonal.assign(dim, 0.0);
  if (options.linear_solver == LinearSolverType::kSparseLdlt && dim > 0) {
    ldlt.analyzePattern(h);
  }
  structure_dirty = false;
}

double PoseGraphOptimizer::Impl::ComputeCost() const {
  double cost = 0.0;
  for (size_t k = 0; k < constraints.size(); ++k) {
    if (!enabled[k]) continue;
    const Constraint& c = constraints[k];
    const Eigen::Vector3d e =
        ComputeResidual(poses[c.from.value], poses[c.to.value], c.measurement);
    double unused;
    cost += Rho(c.loss, e.dot(c.information * e), &unused);
  }
  return 0.5 * cost;
}

double PoseGraphOptimizer::Impl::Linearize(Eigen::VectorXd* gradient) {
  double* values = h.valuePtr();
  std::fill(values, values + h.nonZeros(), 0.0);
  gradient->setZero(3 * num_blocks);
  double cost = 0.0;
  // Adds `block` into the lower triangle at block (a, b), a >= b.
  auto add_block = [&](int a, int b, int pos, const Eigen::Matrix3d& block) {
    for (int c = 0; c < 3; ++c) {
      for (int r = (a == b ? c : 0); r < 3; ++r) {
        values[ValueIndex(a, b, pos, r, c)] += block(r, c);
      }
    }
  };
  Eigen::Matrix3d ji, jj;
  for (size_t k = 0; k < constraints.size(); ++k) {
    if (!enabled[k]) continue;
    const Constraint& c = constraints[k];
    const Eigen::Vector3d e = ComputeResidualAndJacobians(poses[c.from.value], poses[c.to.value],
                                                          c.measurement, &ji, &jj);
    const Eigen::Vector3d omega_e = c.information * e;
    double weight;
    cost += Rho(c.loss, e.dot(omega_e), &weight);
    // Iteratively reweighted Gauss-Newton: the robust loss scales the
    // constraint's information by rho'(s) (Triggs et al. 2000, sec. 6.8,
    // without the second-order correction).
    const Eigen::Matrix3d omega = weight * c.information;
    const int vi = var_block[c.from.value], vj = var_block[c.to.value];
    if (vi >= 0) {
      const Eigen::Matrix3d jt_omega = ji.transpose() * omega;
      gradient->segment<3>(3 * vi) += weight * (ji.transpose() * omega_e);
      add_block(vi, vi, 0, jt_omega * ji);
      if (vj >= 0) {
        const Eigen::Matrix3d hij = jt_omega * jj;
        if (vi > vj) {
          add_block(vi, vj, constraint_pos[k], hij);
        } else {
          add_block(vj, vi, constraint_pos[k], hij.transpose());
        }
      }
    }
    if (vj >= 0) {
      gradient->segment<3>(3 * vj) += weight * (jj.transpose() * omega_e);
      add_block(vj, vj, 0, jj.transpose() * omega * jj);
    }
  }
  for (int v = 0; v < 3 * num_blocks; ++v) h_diagonal[v] = values[col_start[v]];
  return 0.5 * cost;
}

PoseGraphOptimizer::PoseGraphOptimizer(const PoseGraphOptimizerOptions& options)
    : impl_(std::make_unique<Impl>(options)) {
  std::string error;
  SEEKMAP_CHECK(options.IsValid(&error), "PoseGraphOptimizerOptions: %s", error.c_str());
}

PoseGraphOptimizer::~PoseGraphOptimizer() = default;
PoseGraphOptimizer::PoseGraphOptimizer(PoseGraphOptimizer&&) noexcept = default;
PoseGraphOptimizer& PoseGraphOptimizer::operator=(PoseGraphOptimizer&&) noexcept = default;

NodeId PoseGraphOptimizer::AddNode(const Rigid2& initial_pose, NodeKind kind) {
  SEEKMAP_CHECK(std::isfinite(initial_pose.x) && std::isfinite(initial_pose.y) &&
                    std::isfinite(initial_pose.theta),
                "non-finite initial pose");
  impl_->poses.push_back({initial_pose.x, initial_pose.y, NormalizeAngle(initial_pose.theta)});
  impl_->kinds.push_back(kind);
  impl_->fixed.push_back(0);
  impl_->structure_dirty = true;
  return NodeId{static_cast<int64_t>(impl_->poses.size()) - 1};
}

ConstraintId PoseGraphOptimizer::AddConstraint(const Constraint& constraint) {
  const int64_t n = static_cast<int64_t>(impl_->poses.size());
  SEEKMAP_CHECK(constraint.from.value >= 0 && constraint.from.value < n, "unknown node id %lld",
                static_cast<long long>(constraint.from.value));
  SEEKMAP_CHECK(constraint.to.value >= 0 && constraint.to.value < n, "unknown node id %lld",
                static_cast<long long>(constraint.to.value));
  SEEKMAP_CHECK(constraint.from != constraint.to, "constraint from a node to itself");
  const Rigid2& z = constraint.measurement;
  SEEKMAP_CHECK(std::isfinite(z.x) && std::isfinite(z.y) && std::isfinite(z.theta),
                "non-finite measurement");
  const Eigen::Matrix3d& info = constraint.information;
  SEEKMAP_CHECK(info.allFinite(), "non-finite information matrix");
  const double scale = std::max(1.0, info.cwiseAbs().maxCoeff());
  SEEKMAP_CHECK((info - info.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale,
                "information matrix not symmetric");
  SEEKMAP_CHECK(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(info, Eigen::EigenvaluesOnly)
                        .eigenvalues()
                        .minCoeff() >= -1e-9 * scale,
                "information matrix not positive semi-definite");
  SEEKMAP_CHECK(constraint.loss.type == LossType::kNone ||
                    (constraint.loss.scale > 0.0 && std::isfinite(constraint.loss.scale)),
                "robust loss scale must be finite and > 0");
  impl_->constraints.push_back(constraint);
  impl_->enabled.push_back(1);
  impl_->structure_dirty = true;
  return ConstraintId{static_cast<int64_t>(impl_->constraints.size()) - 1};
}

void PoseGraphOptimizer::SetEnabled(ConstraintId id, bool enabled) {
  SEEKMAP_CHECK(id.value >= 0 && id.value < num_constraints(), "unknown constraint id");
  uint8_t& e = impl_->enabled[id.value];
  if ((e != 0) == enabled) return;
  e = enabled ? 1 : 0;
  impl_->structure_dirty = true;
}

bool PoseGraphOptimizer::IsEnabled(ConstraintId id) const {
  SEEKMAP_CHECK(id.value >= 0 && id.value < num_constraints(), "unknown constraint id");
  return impl_->enabled[id.value] != 0;
}

void PoseGraphOptimizer::SetFixed(NodeId id, bool fixed) {
  SEEKMAP_CHECK(id.value >= 0 && id.value < num_nodes(), "unknown node id");
  uint8_t& f = impl_->fixed[id.value];
  if ((f != 0) == fixed) return;
  f = fixed ? 1 : 0;
  impl_->num_fixed += fixed ? 1 : -1;
  impl_->structure_dirty = true;
}

bool PoseGraphOptimizer::IsFixed(NodeId id) const {
  SEEKMAP_CHECK(id.value >= 0 && id.value < num_nodes(), "unknown node id");
  return impl_->fixed[id.value] != 0;
}

void PoseGraphOptimizer::SetPose(NodeId id, const Rigid2& pose) {
  SEEKMAP_CHECK(id.value >= 0 && id.value < num_nodes(), "unknown node id");
  impl_->poses[id.value] = {pose.x, pose.y, NormalizeAngle(pose.theta)};
}

const Rigid2& PoseGraphOptimizer::pose(NodeId id) const {
  SEEKMAP_CHECK(id.value >= 0 && id.value < num_nodes(), "unknown node id");
  return impl_->poses[id.value];
}

NodeKind PoseGraphOptimizer::kind(NodeId id) const {
  SEEKMAP_CHECK(id.value >= 0 && id.value < num_nodes(), "unknown node id");
  return impl_->kinds[id.value];
}

const Constraint& PoseGraphOptimizer::constraint(ConstraintId id) const {
  SEEKMAP_CHECK(id.value >= 0 && id.value < num_constraints(), "unknown constraint id");
  return impl_->constraints[id.value];
}

int PoseGraphOptimizer::num_nodes() const { return static_cast<int>(impl_->poses.size()); }
int PoseGraphOptimizer::num_constraints() const {
  return static_cast<int>(impl_->constraints.size());
}

double PoseGraphOptimizer::Cost() const { return impl_->ComputeCost(); }

Eigen::Vector3d PoseGraphOptimizer::Residual(ConstraintId id) const {
  const Constraint& c = constraint(id);
  return ComputeResidual(impl_->poses[c.from.value], impl_->poses[c.to.value], c.measurement);
}

double PoseGraphOptimizer::SquaredWhitenedError(ConstraintId id) const {
  const Eigen::Vector3d e = Residual(id);
  return e.dot(constraint(id).information * e);
}

SolveSummary PoseGraphOptimizer::Solve() {
  const auto start = std::chrono::steady_clock::now();
  Impl& m = *impl_;
  const PoseGraphOptimizerOptions& o = m.options;
  m.BuildStructureIfDirty();
  SolveSummary summary;
  summary.num_free_nodes = m.num_blocks;
  summary.num_constraints = num_constraints();
  const int dim = 3 * m.num_blocks;

  Eigen::VectorXd gradient;
  double cost = m.Linearize(&gradient);
  summary.initial_cost = cost;
  summary.termination = TerminationType::kMaxIterations;
  double lambda = o.initial_lambda;
  double nu = 2.0;
  std::vector<double> scaling(dim);
  Eigen::VectorXd step(dim);
  std::vector<Rigid2> saved_poses;
  Eigen::MatrixXd dense;
  Eigen::LDLT<Eigen::MatrixXd, Eigen::Lower> dense_ldlt;
  auto update_scaling = [&] {
    for (int v = 0; v < dim; ++v) {
      scaling[v] = std::clamp(m.h_diagonal[v], kMinDiagonal, kMaxDiagonal);
    }
  };
  update_scaling();

  while (true) {
    if (dim == 0 || gradient.lpNorm<Eigen::Infinity>() <= o.gradient_tolerance) {
      summary.termination = TerminationType::kGradientTolerance;
      break;
    }
    if (summary.iterations >= o.max_iterations) {
      summary.termination = TerminationType::kMaxIterations;
      break;
    }
    ++summary.iterations;
    // Marquardt damping: H + lambda * diag(H) (SPA sec. IV-B).
    double* values = m.h.valuePtr();
    for (int v = 0; v < dim; ++v) values[m.col_start[v]] = m.h_diagonal[v] + lambda * scaling[v];
    bool solved = false;
    if (o.linear_solver == LinearSolverType::kSparseLdlt) {
      m.ldlt.factorize(m.h);
      if (m.ldlt.info() == Eigen::Success) {
        step = m.ldlt.solve(-gradient);
        solved = m.ldlt.info() == Eigen::Success;
      }
    } else {
      dense = Eigen::MatrixXd(m.h);
      dense_ldlt.compute(dense);
      if (dense_ldlt.info() == Eigen::Success) {
        step = dense_ldlt.solve(-gradient);
        solved = true;
      }
    }
    solved = solved && step.allFinite();
    if (solved && step.lpNorm<Eigen::Infinity>() <= o.step_tolerance) {
      summary.termination = TerminationType::kStepTolerance;
      break;
    }
    double new_cost = cost;
    double gain_ratio = -1.0;
    if (solved) {
      saved_poses = m.poses;
      for (size_t i = 0; i < m.poses.size(); ++i) {
        const int b = m.var_block[i];
        if (b < 0) continue;
        Rigid2& p = m.poses[i];
        p.x += step[3 * b];
        p.y += step[3 * b + 1];
        p.theta = NormalizeAngle(p.theta + step[3 * b + 2]);
      }
      new_cost = m.ComputeCost();
      // Predicted decrease of the quadratic model (Madsen, Nielsen,
      // Tingleff 2004, "Methods for non-linear least squares problems",
      // eq. 3.14): 0.5 * h^T (lambda * D * h - g).
      double predicted = 0.0;
      for (int v = 0; v < dim; ++v) {
        predicted += step[v] * (lambda * scaling[v] * step[v] - gradient[v]);
      }
      predicted *= 0.5;
      if (std::isfinite(new_cost) && new_cost < cost && predicted > 0.0) {
        gain_ratio = (cost - new_cost) / predicted;
      }
    }
    if (gain_ratio > 0.0) {
      ++summary.accepted_steps;
      const double relative_decrease = (cost - new_cost) / cost;
      lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain_ratio - 1.0, 3));
      lambda = std::max(lambda, 1e-12);
      nu = 2.0;
      cost = m.Linearize(&gradient);
      update_scaling();
      if (relative_decrease < o.function_tolerance) {
        summary.termination = TerminationType::kFunctionTolerance;
        break;
      }
    } else {
      if (solved) m.poses = saved_poses;
      lambda *= nu;
      nu *= 2.0;
      if (lambda > o.max_lambda) {
        summary.termination = TerminationType::kFailure;
        break;
      }
    }
  }
  summary.final_cost = cost;
  summary.solve_time_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace seekmap::pose_graph
