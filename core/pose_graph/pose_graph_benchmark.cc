// Benchmarks of PoseGraphOptimizer on seeded Manhattan-world graphs
// (testing/synthetic_graph.h: ~1 odometry + up to 6 loop closures per node).
//
//   BM_LmStep{Sparse,Dense}/N: one Levenberg-Marquardt iteration (build
//     the structure, linearize, factorize, solve, evaluate) on a fresh
//     optimizer with N nodes; sparse = Eigen::SimplicialLDLT (AMD), dense =
//     Eigen::LDLT on the same normal matrix densified. The only difference
//     is the linear solver, so the ratio printed at the end is the speed-up
//     of the sparse solver over the dense baseline, measured in the same run.
//   BM_FullSolveSparse/N: a complete Solve() from dead reckoning (default
//     options) of the Manhattan graph. Its loop closures connect every pose
//     to nearby poses, so it is a 2D mesh: 15000 nodes give ~12M non-zeros
//     in the factor (a stress case, one iteration only).
//   BM_SubmapGraph{Full,Warm}Solve/N: the Cartographer-style graph the SLAM
//     pipeline builds (trajectory nodes + submap origins, ~6.5 constraints
//     per node: N = 15000 gives ~15.3k nodes, ~99k constraints). Full = from
//     dead reckoning; Warm = Solve() after 1% more trajectory nodes and
//     their constraints were added to a solved graph (the incremental case:
//     structure rebuilt and re-analysed, poses warm-started).
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "core/pose_graph/pose_graph_optimizer.h"
#include "core/pose_graph/testing/synthetic_graph.h"

namespace seekmap::pose_graph {
namespace {

const testing::SyntheticGraph& Graph(int num_nodes) {
  static std::map<int, testing::SyntheticGraph>* graphs =
      new std::map<int, testing::SyntheticGraph>();
  auto it = graphs->find(num_nodes);
  if (it == graphs->end()) {
    testing::SyntheticGraphOptions o;
    o.num_nodes = num_nodes;
    it = graphs->emplace(num_nodes, testing::MakeManhattanGraph(o)).first;
  }
  return it->second;
}

void LmStep(benchmark::State& state, LinearSolverType solver) {
  const testing::SyntheticGraph& graph = Graph(static_cast<int>(state.range(0)));
  PoseGraphOptimizerOptions options;
  options.max_iterations = 1;
  options.linear_solver = solver;
  for (auto _ : state) {
    state.PauseTiming();
    auto opt = std::make_unique<PoseGraphOptimizer>(options);
    testing::LoadInto(graph, opt.get());
    state.ResumeTiming();
    SolveSummary summary = opt->Solve();
    benchmark::DoNotOptimize(summary);
    state.PauseTiming();
    opt.reset();
    state.ResumeTiming();
  }
  state.counters["nodes"] = static_cast<double>(graph.initial.size());
  state.counters["constraints"] = static_cast<double>(graph.constraints.size());
}

void BM_LmStepSparse(benchmark::State& state) { LmStep(state, LinearSolverType::kSparseLdlt); }
void BM_LmStepDense(benchmark::State& state) { LmStep(state, LinearSolverType::kDenseLdlt); }
BENCHMARK(BM_LmStepSparse)->Arg(500)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LmStepDense)->Arg(500)->Arg(2000)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_FullSolveSparse(benchmark::State& state) {
  const testing::SyntheticGraph& graph = Graph(static_cast<int>(state.range(0)));
  SolveSummary summary;
  double rmse = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    auto opt = std::make_unique<PoseGraphOptimizer>();
    testing::LoadInto(graph, opt.get());
    state.ResumeTiming();
    summary = opt->Solve();
    benchmark::DoNotOptimize(summary);
    state.PauseTiming();
    rmse = testing::PositionRmse(*opt, graph.ground_truth);
    opt.reset();
    state.ResumeTiming();
  }
  state.counters["nodes"] = static_cast<double>(graph.initial.size());
  state.counters["constraints"] = static_cast<double>(graph.constraints.size());
  state.counters["lm_iterations"] = summary.iterations;
  state.counters["rmse_m"] = rmse;
  state.counters["converged"] = summary.converged() ? 1 : 0;
}
BENCHMARK(BM_FullSolveSparse)->Arg(500)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FullSolveSparse)->Arg(15000)->Unit(benchmark::kMillisecond)->Iterations(1);

const testing::SubmapGraph& SubmapGraphOf(int num_trajectory_nodes) {
  static std::map<int, testing::SubmapGraph>* graphs = new std::map<int, testing::SubmapGraph>();
  auto it = graphs->find(num_trajectory_nodes);
  if (it == graphs->end()) {
    testing::SubmapGraphOptions o;
    o.trajectory.num_nodes = num_trajectory_nodes;
    it = graphs->emplace(num_trajectory_nodes, testing::MakeSubmapGraph(o)).first;
  }
  return it->second;
}

void BM_SubmapGraphFullSolve(benchmark::State& state) {
  const testing::SyntheticGraph& graph = SubmapGraphOf(static_cast<int>(state.range(0))).graph;
  SolveSummary summary;
  double rmse = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    auto opt = std::make_unique<PoseGraphOptimizer>();
    testing::LoadInto(graph, opt.get());
    state.ResumeTiming();
    summary = opt->Solve();
    benchmark::DoNotOptimize(summary);
    state.PauseTiming();
    rmse = testing::PositionRmse(*opt, graph.ground_truth);
    opt.reset();
    state.ResumeTiming();
  }
  state.counters["nodes"] = static_cast<double>(graph.initial.size());
  state.counters["constraints"] = static_cast<double>(graph.constraints.size());
  state.counters["lm_iterations"] = summary.iterations;
  state.counters["rmse_m"] = rmse;
  state.counters["converged"] = summary.converged() ? 1 : 0;
}
BENCHMARK(BM_SubmapGraphFullSolve)->Arg(2000)->Arg(15000)->Unit(benchmark::kMillisecond);

void BM_SubmapGraphWarmSolve(benchmark::State& state) {
  const testing::SyntheticGraph& graph = SubmapGraphOf(static_cast<int>(state.range(0))).graph;
  const int n = static_cast<int>(graph.initial.size());
  const int cut = n - n / 100;
  PoseGraphOptimizer solved;
  for (int i = 0; i < cut; ++i) solved.AddNode(graph.initial[i]);
  solved.SetFixed(NodeId{0}, true);
  for (const Constraint& c : graph.constraints) {
    if (c.from.value < cut && c.to.value < cut) solved.AddConstraint(c);
  }
  solved.Solve();
  SolveSummary summary;
  for (auto _ : state) {
    state.PauseTiming();
    auto opt = std::make_unique<PoseGraphOptimizer>();
    for (int i = 0; i < cut; ++i) opt->AddNode(solved.pose(NodeId{i}));
    // New nodes: the last solved pose plus dead-reckoned motion.
    for (int i = cut; i < n; ++i) {
      opt->AddNode(opt->pose(NodeId{i - 1}) * Between(graph.initial[i - 1], graph.initial[i]));
    }
    opt->SetFixed(NodeId{0}, true);
    for (const Constraint& c : graph.constraints) opt->AddConstraint(c);
    state.ResumeTiming();
    summary = opt->Solve();
    benchmark::DoNotOptimize(summary);
    state.PauseTiming();
    opt.reset();
    state.ResumeTiming();
  }
  state.counters["nodes"] = n;
  state.counters["constraints"] = static_cast<double>(graph.constraints.size());
  state.counters["lm_iterations"] = summary.iterations;
  state.counters["converged"] = summary.converged() ? 1 : 0;
}
BENCHMARK(BM_SubmapGraphWarmSolve)->Arg(15000)->Unit(benchmark::kMillisecond);

// Console output plus a record of the real time per benchmark, to print
// the sparse / dense ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type == Run::RT_Iteration) {
        times_[run.benchmark_name()] = run.GetAdjustedRealTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void PrintRatios() const {
    for (const char* n : {"500", "2000"}) {
      const auto sparse = times_.find(std::string("BM_LmStepSparse/") + n);
      const auto dense = times_.find(std::string("BM_LmStepDense/") + n + "/iterations:2");
      if (sparse == times_.end() || dense == times_.end()) continue;
      std::printf("one LM step, %s nodes: dense LDLT %.1f ms / sparse LDLT %.2f ms = %.0fx\n", n,
                  dense->second, sparse->second, dense->second / sparse->second);
    }
  }

 private:
  std::map<std::string, double> times_;
};

}  // namespace
}  // namespace seekmap::pose_graph

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  seekmap::pose_graph::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintRatios();
  benchmark::Shutdown();
  return 0;
}
