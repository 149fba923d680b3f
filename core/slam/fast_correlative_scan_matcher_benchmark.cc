// Branch-and-bound loop-closure search (FastCorrelativeScanMatcher::Match)
// against its plain baseline, the exhaustive correlative search over the
// same discretised window (MatchExhaustive, identical result), on one
// input: the synthetic room grid and a 360-beam scan thinned like
// MapBuilder's loop-closure clouds, searched from a pose 0.5 m / 0.1 rad
// off. Linked into slam_benchmark, whose main() prints the ratio after the
// Google Benchmark runs.

#include <time.h>

#include <algorithm>
#include <cstdio>

#include "benchmark/benchmark.h"
#include "core/slam/fast_correlative_scan_matcher.h"
#include "core/slam/testing/synthetic_room.h"

namespace seekmap::slam {
namespace {

struct LoopClosureInput {
  LoopClosureInput()
      : grid(testing::MakeRoomGrid()),
        points(AdaptiveVoxelFilter(
            ToRangeData(testing::SimulateScan(truth, testing::RoomSegments()), RangeDataOptions{})
                .returns,
            AdaptiveVoxelFilterOptions{})) {}
  const Rigid2 truth{0.8, -0.6, 0.4};
  const Rigid2 initial{1.3, -0.9, 0.5};
  ProbabilityGrid grid;
  PointCloud points;
};

const LoopClosureInput& GetLoopClosureInput() {
  static const LoopClosureInput* input = new LoopClosureInput();
  return *input;
}

FastCorrelativeScanMatcherOptions Window(double linear_m, double angular_deg) {
  FastCorrelativeScanMatcherOptions options;
  options.linear_search_window_m = linear_m;
  options.angular_search_window_rad = angular_deg * M_PI / 180.0;
  return options;
}

// range(0): linear window in dm, range(1): angular window in degrees.
void BM_BranchAndBound(benchmark::State& state) {
  const LoopClosureInput& input = GetLoopClosureInput();
  const FastCorrelativeScanMatcher matcher(
      input.grid, Window(state.range(0) / 10.0, static_cast<double>(state.range(1))));
  for (auto _ : state) benchmark::DoNotOptimize(matcher.Match(input.initial, input.points));
  state.counters["points"] = static_cast<double>(input.points.size());
}
BENCHMARK(BM_BranchAndBound)->Args({20, 20})->Args({70, 30})->Unit(benchmark::kMicrosecond);

void BM_ExhaustiveLoopClosure(benchmark::State& state) {
  const LoopClosureInput& input = GetLoopClosureInput();
  const FastCorrelativeScanMatcher matcher(
      input.grid, Window(state.range(0) / 10.0, static_cast<double>(state.range(1))));
  for (auto _ : state) {
    benchmark::DoNotOptimize(matcher.MatchExhaustive(input.initial, input.points));
  }
}
BENCHMARK(BM_ExhaustiveLoopClosure)->Args({20, 20})->Unit(benchmark::kMillisecond);

void BM_BranchAndBoundPrecomputation(benchmark::State& state) {
  const LoopClosureInput& input = GetLoopClosureInput();
  for (auto _ : state) {
    const FastCorrelativeScanMatcher matcher(input.grid, Window(7.0, 30.0));
    benchmark::DoNotOptimize(matcher.MemoryBytes());
  }
}
BENCHMARK(BM_BranchAndBoundPrecomputation)->Unit(benchmark::kMicrosecond);

double ThreadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

template <typename F>
double BestSecondsPerCall(F&& f, int iterations, int repeats) {
  double best = 1e30;
  for (int r = 0; r < repeats; ++r) {
    const double start = ThreadCpuSeconds();
    for (int i = 0; i < iterations; ++i) f();
    best = std::min(best, (ThreadCpuSeconds() - start) / iterations);
  }
  return best;
}

}  // namespace

// Called by slam_benchmark's main() after the benchmarks.
void ReportBranchAndBoundRatio() {
  const LoopClosureInput& input = GetLoopClosureInput();
  const FastCorrelativeScanMatcher matcher(input.grid, Window(2.0, 20.0));
  const auto fast = matcher.Match(input.initial, input.points);
  const auto exhaustive = matcher.MatchExhaustive(input.initial, input.points);
  const double fast_s = BestSecondsPerCall(
      [&] { benchmark::DoNotOptimize(matcher.Match(input.initial, input.points)); }, 50, 5);
  const double exhaustive_s = BestSecondsPerCall(
      [&] { benchmark::DoNotOptimize(matcher.MatchExhaustive(input.initial, input.points)); }, 2,
      3);
  auto describe = [](const std::optional<FastMatchResult>& r) {
    static char text[2][96];
    static int k = 0;
    k ^= 1;
    if (!r.has_value()) {
      std::snprintf(text[k], sizeof(text[k]), "no match");
    } else {
      std::snprintf(text[k], sizeof(text[k]), "(%.3f, %.3f, %.4f) score %.4f", r->pose.x, r->pose.y,
                    r->pose.theta, r->score);
    }
    return text[k];
  };
  std::printf(
      "\nLoop-closure search +-2 m x +-20 deg, %zu points (truth (0.800, -0.600, 0.4000)):\n"
      "  exhaustive      %.3f ms/search %s\n  branch&bound    %.3f ms/search %s\n"
      "  speed ratio branch-and-bound vs exhaustive: %.1fx (same run, same input, thread CPU "
      "time)\n",
      input.points.size(), 1e3 * exhaustive_s, describe(exhaustive), 1e3 * fast_s, describe(fast),
      exhaustive_s / fast_s);
}

}  // namespace seekmap::slam
