// Fast (precomputed rotations + contiguous-run accumulation) vs exhaustive
// (per-candidate transform and lookup) real-time correlative scan matching
// on identical inputs: a synthetic room grid and a 360-beam scan, Intel-like
// windows (+-0.15 m, +-20 deg). After the Google Benchmark runs, main()
// times both again on the same input and prints the speed ratio, then
// does the same for the branch-and-bound loop-closure search
// (fast_correlative_scan_matcher_benchmark.cc).

#include <time.h>

#include <algorithm>
#include <cstdio>

#include "benchmark/benchmark.h"
#include "core/slam/real_time_correlative_scan_matcher.h"
#include "core/slam/testing/synthetic_room.h"

namespace seekmap::slam {
namespace {

struct Input {
  Input()
      : grid(testing::MakeRoomGrid()),
        points(
            ToRangeData(testing::SimulateScan(truth, testing::RoomSegments()), RangeDataOptions{})
                .returns) {}
  const Rigid2 truth{0.8, -0.6, 0.4};
  const Rigid2 initial{0.88, -0.65, 0.5};
  ProbabilityGrid grid;
  PointCloud points;
};

const Input& GetInput() {
  static const Input* input = new Input();
  return *input;
}

RealTimeCorrelativeScanMatcherOptions OptionsForWindow(int angular_window_deg) {
  RealTimeCorrelativeScanMatcherOptions options;
  options.angular_search_window_rad = angular_window_deg * M_PI / 180.0;
  return options;
}

void BM_Fast(benchmark::State& state) {
  const Input& input = GetInput();
  RealTimeCorrelativeScanMatcher matcher(OptionsForWindow(static_cast<int>(state.range(0))));
  int candidates = 0;
  for (auto _ : state) {
    const ScanMatchResult result = matcher.Match(input.initial, input.points, input.grid);
    benchmark::DoNotOptimize(result);
    candidates = result.num_candidates;
  }
  state.counters["candidates"] = candidates;
  state.counters["points"] = static_cast<double>(input.points.size());
}
BENCHMARK(BM_Fast)->Arg(5)->Arg(20)->Unit(benchmark::kMicrosecond);

void BM_Exhaustive(benchmark::State& state) {
  const Input& input = GetInput();
  const RealTimeCorrelativeScanMatcher matcher(OptionsForWindow(static_cast<int>(state.range(0))));
  for (auto _ : state) {
    benchmark::DoNotOptimize(matcher.MatchExhaustive(input.initial, input.points, input.grid));
  }
}
BENCHMARK(BM_Exhaustive)->Arg(5)->Arg(20)->Unit(benchmark::kMicrosecond);

double ThreadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// Best of `repeats` runs of `iterations` calls, in thread CPU time (the
// machine is shared; wall time would charge other people's load).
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

void ReportRatio() {
  const Input& input = GetInput();
  RealTimeCorrelativeScanMatcher matcher(OptionsForWindow(20));
  const ScanMatchResult fast = matcher.Match(input.initial, input.points, input.grid);
  const ScanMatchResult exhaustive =
      matcher.MatchExhaustive(input.initial, input.points, input.grid);
  const double fast_s = BestSecondsPerCall(
      [&] { benchmark::DoNotOptimize(matcher.Match(input.initial, input.points, input.grid)); },
      200, 5);
  const double exhaustive_s = BestSecondsPerCall(
      [&] {
        benchmark::DoNotOptimize(matcher.MatchExhaustive(input.initial, input.points, input.grid));
      },
      10, 3);
  std::printf(
      "\nRTCSM +-0.15 m x +-20 deg, %d candidates, %zu points:\n"
      "  exhaustive %.3f ms/match (score %.4f)\n  fast       %.3f ms/match (score %.4f)\n"
      "  speed ratio fast vs exhaustive: %.1fx (same run, same input, thread CPU time)\n",
      fast.num_candidates, input.points.size(), 1e3 * exhaustive_s, exhaustive.score, 1e3 * fast_s,
      fast.score, exhaustive_s / fast_s);
}

}  // namespace

// fast_correlative_scan_matcher_benchmark.cc.
void ReportBranchAndBoundRatio();

}  // namespace seekmap::slam

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  seekmap::slam::ReportRatio();
  seekmap::slam::ReportBranchAndBoundRatio();
  return 0;
}
