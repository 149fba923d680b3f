// Teaching at 640x480: threshold search (histogram vs the naive rescan per
// threshold, the baseline) and the full pair teaching. A reporter prints the
// naive/histogram ratio of the same run.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "core/vision/teaching.h"

namespace seekmap::vision {
namespace {

struct Views {
  cv::Mat background, with_object;
};

const Views& TestViews() {
  static const Views views = [] {
    Views v;
    cv::Mat small(60, 80, CV_8UC3);
    cv::RNG rng(5);
    rng.fill(small, cv::RNG::UNIFORM, 40, 200);
    cv::resize(small, v.background, {640, 480}, 0, 0, cv::INTER_CUBIC);
    v.with_object = v.background.clone();
    cv::ellipse(v.with_object, {300, 220}, {90, 60}, 20, 0, 360, cv::Scalar(30, 60, 20),
                cv::FILLED);
    for (cv::Mat* m : {&v.background, &v.with_object}) {
      cv::Mat noise(m->size(), CV_8UC3);
      rng.fill(noise, cv::RNG::UNIFORM, 0, 6);
      *m += noise;
    }
    return v;
  }();
  return views;
}

void BM_ThresholdSearchNaive(benchmark::State& state) {
  const cv::Mat diff = DifferenceImage(TestViews().background, TestViews().with_object);
  for (auto _ : state) benchmark::DoNotOptimize(SearchThresholdNaive(diff, TeachingOptions()));
}
BENCHMARK(BM_ThresholdSearchNaive)->Unit(benchmark::kMillisecond);

void BM_ThresholdSearchHistogram(benchmark::State& state) {
  const cv::Mat diff = DifferenceImage(TestViews().background, TestViews().with_object);
  for (auto _ : state) benchmark::DoNotOptimize(SearchThreshold(diff, TeachingOptions()));
}
BENCHMARK(BM_ThresholdSearchHistogram)->Unit(benchmark::kMillisecond);

void BM_ThresholdSearchAndMorphology(benchmark::State& state) {
  const cv::Mat diff = DifferenceImage(TestViews().background, TestViews().with_object);
  for (auto _ : state) {
    const ThresholdChoice choice = SearchThreshold(diff, TeachingOptions());
    const int grow = std::min(choice.threshold, NoiseFloor(diff, TeachingOptions()));
    benchmark::DoNotOptimize(CleanMask(diff, choice.threshold, grow, TeachingOptions()));
  }
}
BENCHMARK(BM_ThresholdSearchAndMorphology)->Unit(benchmark::kMillisecond);

void BM_TeachFromPair(benchmark::State& state) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(TeachFromPair(TestViews().background, TestViews().with_object));
  }
}
BENCHMARK(BM_TeachFromPair)->Unit(benchmark::kMillisecond);

// Console output plus a record of each benchmark's real time per iteration.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type == Run::RT_Iteration) {
        times_[run.benchmark_name()] = {run.GetAdjustedRealTime(), run.GetAdjustedCPUTime()};
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  // {real, cpu} time per iteration; zeros when the benchmark did not run.
  std::pair<double, double> Time(const std::string& name) const {
    const auto it = times_.find(name);
    return it == times_.end() ? std::pair{0.0, 0.0} : it->second;
  }

 private:
  std::map<std::string, std::pair<double, double>> times_;
};

}  // namespace
}  // namespace seekmap::vision

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  seekmap::vision::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto [naive_real, naive_cpu] = reporter.Time("BM_ThresholdSearchNaive");
  const auto [histogram_real, histogram_cpu] = reporter.Time("BM_ThresholdSearchHistogram");
  if (naive_real > 0.0 && histogram_real > 0.0) {
    std::printf(
        "threshold search: naive / histogram = %.1fx real time, %.1fx CPU time (same run)\n",
        naive_real / histogram_real, naive_cpu / histogram_cpu);
  }
  benchmark::Shutdown();
  return 0;
}
