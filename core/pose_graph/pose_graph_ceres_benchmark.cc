// PoseGraphOptimizer against Ceres Solver (testing/ceres_pose_graph.h: the
// same residuals, robust losses and gauge; LM with SPARSE_NORMAL_CHOLESKY,
// one thread) on the same graphs, in one run:
//
//   submap10k  MakeSubmapGraph() with 9780 trajectory nodes + 218 submap
//              origins (~10k nodes, ~65k constraints), node 0 fixed.
//   NAME       every g2o graph listed in the environment variable
//              SEEKMAP_POSE_GRAPHS="NAME=PATH,NAME=PATH" (what
//              `seekmap-eval slam --graph-out` writes: the Intel and ACES
//              SLAM graphs at their local SLAM poses). Unset: only the
//              synthetic graph, with a warning.
//
// Cases, each solved by both with default options (the time is Solve() /
// ceres::Solve() only; building the problem is outside it, as adding nodes
// and constraints is for PoseGraphOptimizer):
//   Full/SOLVER/GRAPH  from the initial poses (dead reckoning).
//   Warm/SOLVER/GRAPH  the SLAM's periodic re-solve: the graph without its
//                      last 90 nodes solved (untimed, by PoseGraphOptimizer,
//                      so that both start from the same poses), then those
//                      nodes added at the solved pose of their predecessor
//                      composed with the dead-reckoned motion, and the whole
//                      graph solved again.
//   Backend/LIB/GRAPH  Full with Ceres on each sparse library this Ceres
//                      build has (SUITE_SPARSE, EIGEN_SPARSE, CX_SPARSE).
//   Full/ceres_autodiff/GRAPH  Full with AutoDiff Jacobians.
// After the runs a table gives per graph and case the time per solve, the
// final cost 0.5 * sum rho(s) (both evaluated by PoseGraphOptimizer::Cost()
// on the solutions), iterations, the ratios time_ceres / time_ours and
// cost_ours / cost_ceres, and the largest difference between the two
// solutions.
//
// Run (graphs from `seekmap-eval slam --log LOG --graph-out FILE`):
//   SEEKMAP_POSE_GRAPHS=intel=/tmp/s19/intel.g2o,aces=/tmp/s19/aces.g2o
//   build/bench/pose_graph_ceres_benchmark   (with that variable set)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "benchmark/benchmark.h"
#include "ceres/types.h"
#include "core/common/rigid2.h"
#include "core/pose_graph/pose_graph_optimizer.h"
#include "core/pose_graph/testing/ceres_pose_graph.h"
#include "core/pose_graph/testing/g2o_graph.h"
#include "core/pose_graph/testing/synthetic_graph.h"

namespace seekmap::pose_graph {
namespace {

// Nodes added between two solves of the SLAM (MapBuilderOptions::
// optimize_every_n_nodes).
constexpr int kWarmNewNodes = 90;
// Timed solves per benchmark (a 10k-node solve takes about a second).
constexpr int kIterations = 3;

struct Graph {
  std::string name;
  std::vector<Rigid2> initial;
  std::vector<Constraint> constraints;
  std::vector<NodeId> fixed;  // Empty: node 0 (both solvers).
};

// The graphs, in table order; filled by main() before any benchmark runs.
std::vector<Graph>& Graphs() {
  static std::vector<Graph>* graphs = new std::vector<Graph>();
  return *graphs;
}

enum class SolverKind { kOurs, kCeres };

// What one solve produced.
struct Solution {
  std::vector<Rigid2> poses;
  double initial_cost = 0.0;  // PoseGraphOptimizer::Cost() at the start.
  double final_cost = 0.0;    // PoseGraphOptimizer::Cost() at `poses`.
  // The solver's own costs (for Ceres: from its residuals, a check that the
  // two solve the same problem).
  double reported_initial_cost = 0.0;
  double reported_cost = 0.0;
  double solve_seconds = 0.0;
  double build_seconds = 0.0;
  int iterations = 0;
  int accepted_steps = 0;
  std::string termination;
  std::string linear_solver;
};

// 0.5 * sum rho(s) at `poses`, by PoseGraphOptimizer itself.
double OurCost(const Graph& graph, const std::vector<Rigid2>& poses) {
  PoseGraphOptimizer optimizer;
  for (const Rigid2& p : poses) optimizer.AddNode(p);
  for (const Constraint& c : graph.constraints) optimizer.AddConstraint(c);
  return optimizer.Cost();
}

Solution SolveOurs(const Graph& graph, const std::vector<Rigid2>& initial) {
  PoseGraphOptimizer optimizer;
  for (const Rigid2& p : initial) optimizer.AddNode(p);
  for (const Constraint& c : graph.constraints) optimizer.AddConstraint(c);
  for (NodeId id : graph.fixed) optimizer.SetFixed(id, true);
  const SolveSummary summary = optimizer.Solve();
  Solution s;
  s.poses.reserve(initial.size());
  for (int i = 0; i < optimizer.num_nodes(); ++i) s.poses.push_back(optimizer.pose(NodeId{i}));
  s.initial_cost = summary.initial_cost;
  s.final_cost = summary.final_cost;
  s.reported_initial_cost = summary.initial_cost;
  s.reported_cost = summary.final_cost;
  s.solve_seconds = summary.solve_time_seconds;
  s.iterations = summary.iterations;
  s.accepted_steps = summary.accepted_steps;
  s.termination = TerminationTypeName(summary.termination);
  s.linear_solver = "SimplicialLDLT (block AMD)";
  return s;
}

Solution SolveCeres(const Graph& graph, const std::vector<Rigid2>& initial,
                    const testing::CeresPoseGraphOptions& options) {
  const testing::CeresSolveResult r =
      testing::SolveWithCeres(initial, graph.constraints, graph.fixed, options);
  Solution s;
  s.poses = r.poses;
  s.initial_cost = OurCost(graph, initial);
  s.final_cost = OurCost(graph, r.poses);
  s.reported_initial_cost = r.initial_cost;
  s.reported_cost = r.final_cost;
  s.solve_seconds = r.solve_time_seconds;
  s.build_seconds = r.problem_build_time_seconds;
  s.iterations = r.iterations;
  s.accepted_steps = r.accepted_steps;
  s.termination = r.termination;
  s.linear_solver = r.linear_solver;
  return s;
}

testing::CeresPoseGraphOptions DefaultCeresOptions() {
  return testing::CeresPoseGraphOptions::FromOptimizerOptions(PoseGraphOptimizerOptions());
}

Solution SolveWith(SolverKind kind, const Graph& graph, const std::vector<Rigid2>& initial) {
  return kind == SolverKind::kOurs ? SolveOurs(graph, initial)
                                   : SolveCeres(graph, initial, DefaultCeresOptions());
}

// The initial poses of the Warm case (computed once per graph): the graph
// without its last kWarmNewNodes nodes solved by PoseGraphOptimizer, then
// the new nodes dead-reckoned from the solved poses.
const std::vector<Rigid2>& WarmInitial(const Graph& graph) {
  static std::map<std::string, std::vector<Rigid2>>* cache =
      new std::map<std::string, std::vector<Rigid2>>();
  const std::string& key = graph.name;
  auto it = cache->find(key);
  if (it != cache->end()) return it->second;
  const int n = static_cast<int>(graph.initial.size());
  const int cut = std::max(1, n - kWarmNewNodes);
  Graph prefix;
  prefix.name = graph.name + "/prefix";
  prefix.initial.assign(graph.initial.begin(), graph.initial.begin() + cut);
  for (const Constraint& c : graph.constraints) {
    if (c.from.value < cut && c.to.value < cut) prefix.constraints.push_back(c);
  }
  for (NodeId id : graph.fixed) {
    if (id.value < cut) prefix.fixed.push_back(id);
  }
  std::vector<Rigid2> warm = SolveOurs(prefix, prefix.initial).poses;
  for (int i = cut; i < n; ++i) {
    warm.push_back(warm[i - 1] * Between(graph.initial[i - 1], graph.initial[i]));
  }
  return cache->emplace(key, std::move(warm)).first->second;
}

// The last reported run of every benchmark, by name.
std::map<std::string, Solution>& Results() {
  static std::map<std::string, Solution>* results = new std::map<std::string, Solution>();
  return *results;
}

// Runs `solve` per iteration with manual timing (the solve time only) and
// records the last solution, with its time replaced by the mean.
template <typename SolveFn>
void RunSolves(benchmark::State& state, const std::string& name, const Graph& graph,
               SolveFn solve) {
  Solution last;
  double total_seconds = 0.0;
  int runs = 0;
  for (auto _ : state) {
    last = solve();
    state.SetIterationTime(last.solve_seconds);
    total_seconds += last.solve_seconds;
    ++runs;
  }
  if (runs > 0) last.solve_seconds = total_seconds / runs;
  state.counters["nodes"] = static_cast<double>(graph.initial.size());
  state.counters["constraints"] = static_cast<double>(graph.constraints.size());
  state.counters["iterations"] = last.iterations;
  state.counters["cost"] = last.final_cost;
  state.counters["build_ms"] = last.build_seconds * 1e3;
  state.SetLabel(last.termination);
  Results()[name] = std::move(last);
}

void RegisterAll() {
  struct CeresVariant {
    std::string name;
    testing::CeresPoseGraphOptions options;
  };
  for (size_t g = 0; g < Graphs().size(); ++g) {
    const std::string& graph_name = Graphs()[g].name;
    for (const char* case_name : {"Full", "Warm"}) {
      const bool warm = std::string_view(case_name) == "Warm";
      for (SolverKind kind : {SolverKind::kOurs, SolverKind::kCeres}) {
        const std::string name = std::string(case_name) +
                                 (kind == SolverKind::kOurs ? "/ours/" : "/ceres/") + graph_name;
        benchmark::RegisterBenchmark(
            name.c_str(),
            [g, kind, warm, name](benchmark::State& state) {
              const Graph& graph = Graphs()[g];
              const std::vector<Rigid2>& initial = warm ? WarmInitial(graph) : graph.initial;
              RunSolves(state, name, graph, [&] { return SolveWith(kind, graph, initial); });
            })
            ->UseManualTime()
            ->Iterations(kIterations)
            ->Unit(benchmark::kMillisecond);
      }
    }
    std::vector<CeresVariant> variants;
    for (ceres::SparseLinearAlgebraLibraryType library :
         {ceres::SUITE_SPARSE, ceres::EIGEN_SPARSE, ceres::CX_SPARSE}) {
      if (!ceres::IsSparseLinearAlgebraLibraryTypeAvailable(library)) continue;
      testing::CeresPoseGraphOptions options = DefaultCeresOptions();
      options.sparse_library = library;
      variants.push_back(
          {std::string("Backend/") + ceres::SparseLinearAlgebraLibraryTypeToString(library) + "/",
           options});
    }
    testing::CeresPoseGraphOptions autodiff = DefaultCeresOptions();
    autodiff.analytic_jacobians = false;
    variants.push_back({"Full/ceres_autodiff/", autodiff});
    for (const CeresVariant& v : variants) {
      const std::string name = v.name + graph_name;
      const testing::CeresPoseGraphOptions options = v.options;
      benchmark::RegisterBenchmark(name.c_str(),
                                   [g, options, name](benchmark::State& state) {
                                     const Graph& graph = Graphs()[g];
                                     RunSolves(state, name, graph, [&] {
                                       return SolveCeres(graph, graph.initial, options);
                                     });
                                   })
          ->UseManualTime()
          ->Iterations(kIterations)
          ->Unit(benchmark::kMillisecond);
    }
  }
}

// Largest position (metres) and angle (radians) difference.
void MaxDifference(const std::vector<Rigid2>& a, const std::vector<Rigid2>& b, double* position_m,
                   double* angle_rad) {
  *position_m = 0.0;
  *angle_rad = 0.0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    *position_m = std::max(*position_m, std::hypot(a[i].x - b[i].x, a[i].y - b[i].y));
    *angle_rad = std::max(*angle_rad, std::abs(NormalizeAngle(a[i].theta - b[i].theta)));
  }
}

void PrintTable() {
  std::printf(
      "\nPoseGraphOptimizer (ours) vs Ceres, same graphs, one thread; time = mean per solve.\n"
      "cost = 0.5 * sum rho(s) evaluated by PoseGraphOptimizer::Cost() on each solution.\n");
  std::printf("%-5s %-10s %6s %6s | %9s %9s %7s | %13s %13s %11s | %8s %8s | %9s %9s\n", "case",
              "graph", "nodes", "constr", "ours_ms", "ceres_ms", "tc/to", "cost_ours", "cost_ceres",
              "co/cc", "it_ours", "it_ceres", "max_dp_m", "max_dth");
  std::string ceres_solver;
  for (const char* case_name : {"Full", "Warm"}) {
    for (const Graph& graph : Graphs()) {
      const auto ours = Results().find(std::string(case_name) + "/ours/" + graph.name);
      const auto ceres = Results().find(std::string(case_name) + "/ceres/" + graph.name);
      if (ours == Results().end() || ceres == Results().end()) continue;
      const Solution& o = ours->second;
      const Solution& c = ceres->second;
      ceres_solver = c.linear_solver;
      double dp = 0.0;
      double dth = 0.0;
      MaxDifference(o.poses, c.poses, &dp, &dth);
      std::printf(
          "%-5s %-10s %6zu %6zu | %9.1f %9.1f %7.2f | %13.6e %13.6e %11.8f | %4d(%2d) %4d(%2d) | "
          "%9.2e %9.2e\n",
          case_name, graph.name.c_str(), graph.initial.size(), graph.constraints.size(),
          o.solve_seconds * 1e3, c.solve_seconds * 1e3, c.solve_seconds / o.solve_seconds,
          o.final_cost, c.final_cost, o.final_cost / c.final_cost, o.iterations, o.accepted_steps,
          c.iterations, c.accepted_steps, dp, dth);
      // The two must agree on the problem: same start, same cost there.
      const double initial_gap = std::abs(o.initial_cost - c.reported_initial_cost) /
                                 std::max(1e-300, std::abs(o.initial_cost));
      const double ceres_gap =
          std::abs(c.reported_cost - c.final_cost) / std::max(1e-300, std::abs(c.final_cost));
      if (initial_gap > 1e-9 || ceres_gap > 1e-6) {
        std::printf(
            "  WARNING %s/%s: the problems differ: initial cost ours %.9e, Ceres' %.9e; Ceres' "
            "final cost %.9e, ours on its solution %.9e\n",
            case_name, graph.name.c_str(), o.initial_cost, c.reported_initial_cost, c.reported_cost,
            c.final_cost);
      }
      std::printf("  termination: ours %s, ceres %s; ceres problem build %.1f ms\n",
                  o.termination.c_str(), c.termination.c_str(), c.build_seconds * 1e3);
    }
  }
  std::printf(
      "tc/to = time_ceres / time_ours (> 1: ours faster); co/cc = cost_ours / cost_ceres\n");
  std::printf("Ceres: %s, num_threads 1, LM, analytic Jacobians\n", ceres_solver.c_str());
  if (std::getenv("SEEKMAP_POSE_GRAPHS") == nullptr) {
    std::printf("*** SEEKMAP_POSE_GRAPHS not set: the real SLAM graphs were SKIPPED. ***\n");
  }

  std::printf("\nCeres variants, Full case (time per solve, ms; ratio to the default ceres):\n");
  for (const Graph& graph : Graphs()) {
    const auto base = Results().find("Full/ceres/" + graph.name);
    if (base == Results().end()) continue;
    for (const auto& [name, s] : Results()) {
      const bool variant =
          name.rfind("Backend/", 0) == 0 || name.rfind("Full/ceres_autodiff/", 0) == 0;
      if (!variant || name.substr(name.rfind('/') + 1) != graph.name) continue;
      std::printf("  %-32s %9.1f ms  x%.2f  cost %.6e  iterations %d  (%s)\n", name.c_str(),
                  s.solve_seconds * 1e3, s.solve_seconds / base->second.solve_seconds, s.final_cost,
                  s.iterations, s.linear_solver.c_str());
    }
  }
}

// Adds the g2o graphs named in SEEKMAP_POSE_GRAPHS; false (after a message)
// when the variable is malformed or a graph cannot be read.
bool LoadRealGraphs() {
  const char* spec = std::getenv("SEEKMAP_POSE_GRAPHS");
  if (spec == nullptr || *spec == '\0') {
    std::fprintf(stderr,
                 "\n*** SEEKMAP_POSE_GRAPHS is not set: SKIPPING the real SLAM graphs (Intel, "
                 "ACES). ***\n*** Set e.g. "
                 "SEEKMAP_POSE_GRAPHS=intel=/tmp/s19/intel.g2o,aces=/tmp/s19/aces.g2o (files from "
                 "`seekmap-eval slam --graph-out`). ***\n\n");
    return true;
  }
  std::string_view rest(spec);
  while (!rest.empty()) {
    const size_t comma = rest.find(',');
    const std::string_view entry = rest.substr(0, comma);
    rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
    if (entry.empty()) continue;
    const size_t eq = entry.find('=');
    if (eq == std::string_view::npos || eq == 0 || eq + 1 == entry.size()) {
      std::fprintf(stderr, "SEEKMAP_POSE_GRAPHS: entry \"%.*s\" is not NAME=PATH\n",
                   static_cast<int>(entry.size()), entry.data());
      return false;
    }
    const std::string path(entry.substr(eq + 1));
    absl::StatusOr<testing::G2oGraph> g2o = testing::ReadG2oGraph(path);
    if (!g2o.ok()) {
      std::fprintf(stderr, "SEEKMAP_POSE_GRAPHS: %s\n",
                   std::string(g2o.status().message()).c_str());
      return false;
    }
    Graphs().push_back({std::string(entry.substr(0, eq)), std::move(g2o->initial),
                        std::move(g2o->constraints), std::move(g2o->fixed)});
  }
  return true;
}

void AddSyntheticGraph() {
  testing::SubmapGraphOptions o;
  o.trajectory.num_nodes = 9780;  // + 218 submap origins = 9998 nodes.
  testing::SubmapGraph submap = testing::MakeSubmapGraph(o);
  Graphs().push_back({"submap10k",
                      std::move(submap.graph.initial),
                      std::move(submap.graph.constraints),
                      {NodeId{0}}});
}

}  // namespace
}  // namespace seekmap::pose_graph

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  seekmap::pose_graph::AddSyntheticGraph();
  if (!seekmap::pose_graph::LoadRealGraphs()) return 1;
  seekmap::pose_graph::RegisterAll();
  benchmark::RunSpecifiedBenchmarks();
  seekmap::pose_graph::PrintTable();
  benchmark::Shutdown();
  return 0;
}
