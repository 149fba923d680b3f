#include "core/pose_graph/pose_graph_optimizer.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/common/rigid2.h"
#include "core/pose_graph/testing/synthetic_graph.h"
#include "gtest/gtest.h"

namespace seekmap::pose_graph {
namespace {

constexpr double kSigmaXy = 0.02;
constexpr double kSigmaTheta = 0.005;

Eigen::Matrix3d Information(double sigma_xy, double sigma_theta) {
  return Eigen::Vector3d(1 / (sigma_xy * sigma_xy), 1 / (sigma_xy * sigma_xy),
                         1 / (sigma_theta * sigma_theta))
      .asDiagonal();
}

Constraint MakeConstraint(int from, int to, const Rigid2& z,
                          const Eigen::Matrix3d& info = Information(kSigmaXy, kSigmaTheta),
                          RobustLoss loss = {}) {
  Constraint c;
  c.from = NodeId{from};
  c.to = NodeId{to};
  c.measurement = z;
  c.information = info;
  c.loss = loss;
  return c;
}

// A square of side 10 m walked counter-clockwise in 1 m steps: 40 poses,
// pose 40 would coincide with pose 0.
std::vector<Rigid2> SquareTrajectory() {
  std::vector<Rigid2> truth;
  Rigid2 p;
  for (int side = 0; side < 4; ++side) {
    for (int step = 0; step < 10; ++step) {
      truth.push_back(p);
      p = p * Rigid2{1.0, 0.0, step == 9 ? M_PI_2 : 0.0};
    }
  }
  return truth;
}

struct SquareGraph {
  std::vector<Rigid2> truth;
  std::vector<Rigid2> odometry;  // Measured motion i -> i + 1.
};

// Noisy odometry along the square (seeded).
SquareGraph MakeSquare(uint32_t seed) {
  SquareGraph g;
  g.truth = SquareTrajectory();
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (size_t i = 0; i + 1 < g.truth.size(); ++i) {
    g.odometry.push_back(Between(g.truth[i], g.truth[i + 1]) * Rigid2{kSigmaXy * normal(rng),
                                                                      kSigmaXy * normal(rng),
                                                                      kSigmaTheta * normal(rng)});
  }
  return g;
}

// Loads the square: dead-reckoned initial estimates with an extra heading
// bias of `bias_radians` per step (a poor initial guess), odometry
// constraints, node 0 fixed at the true origin.
void LoadSquare(const SquareGraph& g, double bias_radians, PoseGraphOptimizer* opt) {
  Rigid2 p = g.truth[0];
  opt->AddNode(p);
  for (size_t i = 0; i < g.odometry.size(); ++i) {
    p = p * g.odometry[i] * Rigid2{0.0, 0.0, bias_radians};
    opt->AddNode(p);
    opt->AddConstraint(MakeConstraint(i, i + 1, g.odometry[i]));
  }
  opt->SetFixed(NodeId{0}, true);
}

double MaxPositionError(const PoseGraphOptimizer& opt, const std::vector<Rigid2>& truth) {
  double worst = 0.0;
  for (size_t i = 0; i < truth.size(); ++i) {
    const Rigid2& p = opt.pose(NodeId{static_cast<int64_t>(i)});
    worst = std::max(worst, std::hypot(p.x - truth[i].x, p.y - truth[i].y));
  }
  return worst;
}

TEST(PoseGraphOptimizerOptionsTest, DefaultsAreValidAndBadFieldsAreNamed) {
  std::string error;
  EXPECT_TRUE(PoseGraphOptimizerOptions{}.IsValid(&error)) << error;
  PoseGraphOptimizerOptions o;
  o.max_iterations = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("max_iterations"), std::string::npos);
  o = {};
  o.initial_lambda = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("initial_lambda"), std::string::npos);
  o = {};
  o.function_tolerance = std::nan("");
  EXPECT_FALSE(o.IsValid(nullptr));
}

TEST(PoseGraphOptimizerTest, SquareLoopClosureRecoversGroundTruth) {
  const SquareGraph g = MakeSquare(1);
  PoseGraphOptimizer opt;
  LoadSquare(g, 0.02, &opt);
  // Loop closure: pose 0 seen from pose 39 (one step before the corner).
  opt.AddConstraint(MakeConstraint(39, 0, Between(g.truth[39], g.truth[0])));
  const double initial_error = MaxPositionError(opt, g.truth);
  const SolveSummary summary = opt.Solve();
  EXPECT_TRUE(summary.converged()) << summary.ToString();
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_GT(initial_error, 2.0);
  // Odometry noise of 2 cm / 0.3 deg per step leaves ~0.02 rad of heading
  // uncertainty halfway round, i.e. ~0.2 m at 10 m: that is the floor.
  EXPECT_LT(MaxPositionError(opt, g.truth), 0.3) << summary.ToString();
  // The final cost is about chi^2 with 3 * 40 - 3 * 39 = 3 degrees of
  // freedom... plus the noise itself; far from the initial cost anyway.
  EXPECT_LT(summary.final_cost, 50.0);
}

TEST(PoseGraphOptimizerTest, NoiseFreeSquareIsRecoveredExactly) {
  SquareGraph g;
  g.truth = SquareTrajectory();
  for (size_t i = 0; i + 1 < g.truth.size(); ++i) {
    g.odometry.push_back(Between(g.truth[i], g.truth[i + 1]));
  }
  PoseGraphOptimizer opt;
  LoadSquare(g, 0.05, &opt);  // 0.05 rad per step: ends ~8 m off.
  opt.AddConstraint(MakeConstraint(39, 0, Between(g.truth[39], g.truth[0])));
  const SolveSummary summary = opt.Solve();
  EXPECT_TRUE(summary.converged()) << summary.ToString();
  EXPECT_LT(MaxPositionError(opt, g.truth), 1e-5) << summary.ToString();
}

TEST(PoseGraphOptimizerTest, ADisabledConstraintIsLeftOutUntilEnabled) {
  // A false closure (pose 20 seen 3 m off), disabled, changes nothing: the
  // solve equals that of the graph without it; enabled again, it equals
  // that of the graph that always had it.
  const SquareGraph g = MakeSquare(1);
  const Constraint true_closure = MakeConstraint(39, 0, Between(g.truth[39], g.truth[0]));
  const Constraint false_closure =
      MakeConstraint(0, 20, Between(g.truth[0], g.truth[20]) * Rigid2{3.0, 0.0, 0.0});
  PoseGraphOptimizer with, without, always;
  for (PoseGraphOptimizer* opt : {&with, &without, &always}) {
    LoadSquare(g, 0.02, opt);
    opt->AddConstraint(true_closure);
  }
  const ConstraintId id = with.AddConstraint(false_closure);
  always.AddConstraint(false_closure);
  EXPECT_TRUE(with.IsEnabled(id));
  with.SetEnabled(id, false);
  EXPECT_FALSE(with.IsEnabled(id));
  EXPECT_NEAR(with.Cost(), without.Cost(), 1e-9 * without.Cost());
  with.Solve();
  without.Solve();
  for (int i = 0; i < with.num_nodes(); ++i) {
    EXPECT_NEAR(with.pose(NodeId{i}).x, without.pose(NodeId{i}).x, 1e-9);
    EXPECT_NEAR(with.pose(NodeId{i}).y, without.pose(NodeId{i}).y, 1e-9);
  }
  with.SetEnabled(id, true);
  with.Solve();
  always.Solve();
  double worst = 0.0;
  for (int i = 0; i < with.num_nodes(); ++i) {
    worst = std::max(worst, std::hypot(with.pose(NodeId{i}).x - always.pose(NodeId{i}).x,
                                       with.pose(NodeId{i}).y - always.pose(NodeId{i}).y));
  }
  EXPECT_LT(worst, 1e-3);
  // And the false closure did pull once enabled.
  EXPECT_GT(std::hypot(with.pose(NodeId{20}).x - without.pose(NodeId{20}).x,
                       with.pose(NodeId{20}).y - without.pose(NodeId{20}).y),
            0.5);
}

TEST(PoseGraphOptimizerTest, ChainOnlyGraphStaysPut) {
  const SquareGraph g = MakeSquare(2);
  PoseGraphOptimizer opt;
  LoadSquare(g, 0.0, &opt);  // Initial estimates satisfy every constraint.
  std::vector<Rigid2> before;
  for (int i = 0; i < opt.num_nodes(); ++i) before.push_back(opt.pose(NodeId{i}));
  const SolveSummary summary = opt.Solve();
  EXPECT_TRUE(summary.converged()) << summary.ToString();
  EXPECT_LT(summary.initial_cost, 1e-12);
  EXPECT_LE(summary.final_cost, summary.initial_cost + 1e-15);
  for (int i = 0; i < opt.num_nodes(); ++i) {
    EXPECT_NEAR(opt.pose(NodeId{i}).x, before[i].x, 1e-9);
    EXPECT_NEAR(opt.pose(NodeId{i}).y, before[i].y, 1e-9);
    EXPECT_NEAR(NormalizeAngle(opt.pose(NodeId{i}).theta - before[i].theta), 0.0, 1e-9);
  }
}

TEST(PoseGraphOptimizerTest, AngleWrapNearPi) {
  PoseGraphOptimizer opt;
  const NodeId a = opt.AddNode({0.0, 0.0, M_PI - 0.01});
  // Start b on the other side of the cut, 0.04 rad off its true heading.
  const NodeId b = opt.AddNode({-0.5, 0.5, -M_PI + 0.05});
  opt.SetFixed(a, true);
  // b is 1 m ahead of a in a's frame (a faces -x), turned by +0.02 rad,
  // written un-normalised (2 pi + 0.02) to exercise wrapping of z too.
  const ConstraintId c = opt.AddConstraint(MakeConstraint(
      a.value, b.value, Rigid2{1.0, 0.0, 2 * M_PI + 0.02}, Information(kSigmaXy, kSigmaTheta)));
  const SolveSummary summary = opt.Solve();
  EXPECT_TRUE(summary.converged()) << summary.ToString();
  const Rigid2 expected = opt.pose(a) * Rigid2{1.0, 0.0, 0.02};
  EXPECT_NEAR(opt.pose(b).x, expected.x, 1e-6);
  EXPECT_NEAR(opt.pose(b).y, expected.y, 1e-6);
  EXPECT_NEAR(opt.pose(b).theta, -M_PI + 0.01, 1e-6);
  EXPECT_LT(opt.Residual(c).norm(), 1e-6);
  EXPECT_LT(summary.final_cost, 1e-9);
}

TEST(PoseGraphOptimizerTest, CircleCrossingPiWithLoopClosure) {
  // 16 poses on a circle, heading tangent: headings pass through +-pi
  // halfway round. Noise-free measurements, perturbed initial estimates.
  constexpr int kN = 16;
  std::vector<Rigid2> truth;
  for (int i = 0; i < kN; ++i) {
    const double phi = 2 * M_PI * i / kN;
    truth.push_back({5 * std::cos(phi), 5 * std::sin(phi), NormalizeAngle(phi + M_PI_2)});
  }
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  PoseGraphOptimizer opt;
  for (int i = 0; i < kN; ++i) {
    opt.AddNode(i == 0 ? truth[0]
                       : Rigid2{truth[i].x + 0.3 * normal(rng), truth[i].y + 0.3 * normal(rng),
                                truth[i].theta + 0.1 * normal(rng)});
  }
  for (int i = 0; i < kN; ++i) {
    const int j = (i + 1) % kN;
    opt.AddConstraint(MakeConstraint(i, j, Between(truth[i], truth[j])));
  }
  opt.SetFixed(NodeId{0}, true);
  const SolveSummary summary = opt.Solve();
  EXPECT_TRUE(summary.converged()) << summary.ToString();
  EXPECT_LT(summary.final_cost, 1e-9);
  EXPECT_LT(MaxPositionError(opt, truth), 1e-5);
  for (int i = 0; i < kN; ++i) {
    EXPECT_NEAR(NormalizeAngle(opt.pose(NodeId{i}).theta - truth[i].theta), 0.0, 1e-6) << i;
  }
}

TEST(PoseGraphOptimizerTest, RotatedFrameMeasurement) {
  // The measurement is in the frame of `from`: with `from` facing +y, a
  // forward motion of 2 m moves +y in the world.
  PoseGraphOptimizer opt;
  const NodeId a = opt.AddNode({1.0, 1.0, M_PI_2});
  const NodeId b = opt.AddNode({0.0, 0.0, 0.0});
  opt.SetFixed(a, true);
  opt.AddConstraint(MakeConstraint(a.value, b.value, Rigid2{2.0, 0.5, -M_PI_2}));
  EXPECT_TRUE(opt.Solve().converged());
  EXPECT_NEAR(opt.pose(b).x, 0.5, 1e-6);
  EXPECT_NEAR(opt.pose(b).y, 3.0, 1e-6);
  EXPECT_NEAR(opt.pose(b).theta, 0.0, 1e-6);
}

// Square with one true loop closure and, if `with_false_closure`, a false
// one (pose 10 "is" pose 30, 10 m away in truth), all loop closures with
// the confident information of a scan match and `loss`. Returns the poses.
std::vector<Rigid2> SolveSquareWithLoopClosures(RobustLoss loss, bool with_false_closure) {
  const SquareGraph g = MakeSquare(4);
  PoseGraphOptimizer opt;
  LoadSquare(g, 0.0, &opt);
  opt.AddConstraint(MakeConstraint(39, 0, Between(g.truth[39], g.truth[0]),
                                   Information(kSigmaXy, kSigmaTheta), loss));
  if (with_false_closure) {
    opt.AddConstraint(
        MakeConstraint(10, 30, Rigid2{0.1, 0.0, M_PI}, Information(kSigmaXy, kSigmaTheta), loss));
  }
  const SolveSummary summary = opt.Solve();
  EXPECT_NE(summary.termination, TerminationType::kFailure) << summary.ToString();
  std::vector<Rigid2> poses;
  for (int i = 0; i < opt.num_nodes(); ++i) poses.push_back(opt.pose(NodeId{i}));
  return poses;
}

double MaxDistance(const std::vector<Rigid2>& a, const std::vector<Rigid2>& b) {
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    worst = std::max(worst, std::hypot(a[i].x - b[i].x, a[i].y - b[i].y));
  }
  return worst;
}

TEST(PoseGraphOptimizerTest, RobustLossDownweightsFalseLoopClosure) {
  // Reference: the same graph without the false loop closure.
  const std::vector<Rigid2> reference = SolveSquareWithLoopClosures({}, false);
  const std::vector<Rigid2> truth = SquareTrajectory();
  ASSERT_LT(MaxDistance(reference, truth), 0.3);
  const double without_loss = MaxDistance(SolveSquareWithLoopClosures({}, true), reference);
  const RobustLoss cauchy{LossType::kCauchy, 3.0};
  const double with_cauchy = MaxDistance(SolveSquareWithLoopClosures(cauchy, true), reference);
  const RobustLoss huber{LossType::kHuber, 3.0};
  const double with_huber = MaxDistance(SolveSquareWithLoopClosures(huber, true), reference);
  // Without a loss, the false closure drags poses 10 and 30 metres.
  EXPECT_GT(without_loss, 2.0);
  // Cauchy (redescending) all but removes it.
  EXPECT_LT(with_cauchy, 0.05);
  // Huber bounds its influence (linear, not quadratic): better than none.
  EXPECT_LT(with_huber, 0.5 * without_loss);
  // The true loop closure alone with a loss converges to the same answer.
  EXPECT_LT(MaxDistance(SolveSquareWithLoopClosures(cauchy, false), reference), 0.02);
}

TEST(PoseGraphOptimizerTest, FixedNodesDefineTheGauge) {
  const SquareGraph g = MakeSquare(5);
  {
    // No node fixed: node 0 is held where it is.
    PoseGraphOptimizer opt;
    opt.AddNode({3.0, -2.0, 1.0});
    opt.AddNode({0.0, 0.0, 0.0});
    opt.AddConstraint(MakeConstraint(0, 1, Rigid2{1.0, 0.0, 0.0}));
    EXPECT_TRUE(opt.Solve().converged());
    EXPECT_EQ(opt.pose(NodeId{0}).x, 3.0);
    EXPECT_EQ(opt.pose(NodeId{0}).y, -2.0);
    EXPECT_EQ(opt.pose(NodeId{0}).theta, 1.0);
    EXPECT_NEAR(opt.pose(NodeId{1}).x, 3.0 + std::cos(1.0), 1e-6);
  }
  {
    // Fixing a node other than 0 moves node 0 instead.
    PoseGraphOptimizer opt;
    LoadSquare(g, 0.01, &opt);
    opt.SetFixed(NodeId{0}, false);
    opt.SetFixed(NodeId{20}, true);
    const Rigid2 anchor = opt.pose(NodeId{20});
    EXPECT_TRUE(opt.IsFixed(NodeId{20}));
    EXPECT_FALSE(opt.IsFixed(NodeId{0}));
    opt.AddConstraint(MakeConstraint(39, 0, Between(g.truth[39], g.truth[0])));
    EXPECT_TRUE(opt.Solve().converged());
    EXPECT_EQ(opt.pose(NodeId{20}).x, anchor.x);
    EXPECT_EQ(opt.pose(NodeId{20}).y, anchor.y);
    EXPECT_EQ(opt.pose(NodeId{20}).theta, anchor.theta);
  }
  {
    // Two fixed nodes both stay, the rest is bent between them.
    PoseGraphOptimizer opt;
    LoadSquare(g, 0.0, &opt);
    opt.SetPose(NodeId{39}, g.truth[39] * Rigid2{0.5, 0.5, 0.1});
    opt.SetFixed(NodeId{39}, true);
    const Rigid2 p39 = opt.pose(NodeId{39});
    opt.Solve();
    EXPECT_EQ(opt.pose(NodeId{0}).x, g.truth[0].x);
    EXPECT_EQ(opt.pose(NodeId{39}).x, p39.x);
    EXPECT_EQ(opt.pose(NodeId{39}).theta, p39.theta);
  }
}

TEST(PoseGraphOptimizerTest, SparseAndDenseSolversAgree) {
  testing::SyntheticGraphOptions o;
  o.num_nodes = 150;
  const testing::SyntheticGraph graph = testing::MakeManhattanGraph(o);
  PoseGraphOptimizer sparse;
  PoseGraphOptimizerOptions dense_options;
  dense_options.linear_solver = LinearSolverType::kDenseLdlt;
  PoseGraphOptimizer dense(dense_options);
  testing::LoadInto(graph, &sparse);
  testing::LoadInto(graph, &dense);
  const SolveSummary s = sparse.Solve();
  const SolveSummary d = dense.Solve();
  EXPECT_TRUE(s.converged()) << s.ToString();
  EXPECT_EQ(s.iterations, d.iterations);
  EXPECT_NEAR(s.final_cost, d.final_cost, 1e-6 * s.final_cost);
  for (int i = 0; i < sparse.num_nodes(); ++i) {
    EXPECT_NEAR(sparse.pose(NodeId{i}).x, dense.pose(NodeId{i}).x, 1e-6);
    EXPECT_NEAR(sparse.pose(NodeId{i}).y, dense.pose(NodeId{i}).y, 1e-6);
  }
  EXPECT_LT(testing::PositionRmse(sparse, graph.ground_truth), 0.1);
}

TEST(PoseGraphOptimizerTest, IncrementalSolveWarmStarts) {
  testing::SyntheticGraphOptions o;
  o.num_nodes = 400;
  const testing::SyntheticGraph graph = testing::MakeManhattanGraph(o);
  // Feed the first half, solve, then the rest seeded from the optimized
  // estimate of the last node plus odometry, and solve again.
  PoseGraphOptimizer opt;
  const int half = o.num_nodes / 2;
  auto in_first_half = [half](const Constraint& c) {
    return c.from.value < half && c.to.value < half;
  };
  for (int i = 0; i < half; ++i) opt.AddNode(graph.initial[i]);
  opt.SetFixed(NodeId{0}, true);
  for (const Constraint& c : graph.constraints) {
    if (in_first_half(c)) opt.AddConstraint(c);
  }
  const SolveSummary first = opt.Solve();
  EXPECT_TRUE(first.converged()) << first.ToString();
  for (int i = half; i < o.num_nodes; ++i) {
    const Rigid2 prev_initial = graph.initial[i - 1];
    const Rigid2 seeded = opt.pose(NodeId{i - 1}) * Between(prev_initial, graph.initial[i]);
    opt.AddNode(seeded);
  }
  for (const Constraint& c : graph.constraints) {
    if (!in_first_half(c)) opt.AddConstraint(c);
  }
  EXPECT_EQ(opt.num_constraints(), static_cast<int>(graph.constraints.size()));
  const SolveSummary second = opt.Solve();
  EXPECT_TRUE(second.converged()) << second.ToString();
  // A third solve has nothing left to do.
  const SolveSummary third = opt.Solve();
  EXPECT_LE(third.iterations, 2) << third.ToString();
  EXPECT_NEAR(third.final_cost, second.final_cost, 1e-6 * second.final_cost);

  PoseGraphOptimizer batch;
  testing::LoadInto(graph, &batch);
  const SolveSummary batch_summary = batch.Solve();
  EXPECT_NEAR(second.final_cost, batch_summary.final_cost, 1e-3 * batch_summary.final_cost);
  EXPECT_LT(testing::PositionRmse(opt, graph.ground_truth), 0.1);
}

TEST(PoseGraphOptimizerTest, KindsAndAccessors) {
  PoseGraphOptimizer opt;
  const NodeId n = opt.AddNode({0, 0, 0}, NodeKind::kTrajectory);
  const NodeId s = opt.AddNode({1, 0, 7.0}, NodeKind::kSubmap);
  EXPECT_EQ(n.value, 0);
  EXPECT_EQ(s.value, 1);
  EXPECT_EQ(opt.kind(s), NodeKind::kSubmap);
  EXPECT_NEAR(opt.pose(s).theta, NormalizeAngle(7.0), 1e-12);  // Stored wrapped.
  const ConstraintId c = opt.AddConstraint(MakeConstraint(0, 1, Rigid2{1, 0, 0}));
  EXPECT_EQ(c.value, 0);
  EXPECT_EQ(opt.num_constraints(), 1);
  EXPECT_GT(opt.SquaredWhitenedError(c), 0.0);
  EXPECT_NEAR(opt.Cost(), 0.5 * opt.SquaredWhitenedError(c), 1e-12);
}

TEST(PoseGraphOptimizerDeathTest, RejectsBadConstraints) {
  PoseGraphOptimizer opt;
  opt.AddNode({});
  opt.AddNode({});
  EXPECT_DEATH(opt.AddConstraint(MakeConstraint(0, 5, {})), "unknown node id");
  EXPECT_DEATH(opt.AddConstraint(MakeConstraint(0, 0, {})), "itself");
  Eigen::Matrix3d asymmetric = Eigen::Matrix3d::Identity();
  asymmetric(0, 1) = 1.0;
  EXPECT_DEATH(opt.AddConstraint(MakeConstraint(0, 1, {}, asymmetric)), "symmetric");
  EXPECT_DEATH(opt.AddConstraint(MakeConstraint(0, 1, {}, -Eigen::Matrix3d::Identity())),
               "semi-definite");
  EXPECT_DEATH(opt.AddConstraint(
                   MakeConstraint(0, 1, {}, Eigen::Matrix3d::Identity(), {LossType::kHuber, 0})),
               "scale");
}

}  // namespace
}  // namespace seekmap::pose_graph
