// Exact latency statistics over recorded samples (no histograms, no
// interpolation): what seekmap-eval reports as p50/p90/p99/max.
#ifndef SEEKMAP_TOOLS_EVAL_LATENCY_STATS_H_
#define SEEKMAP_TOOLS_EVAL_LATENCY_STATS_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace seekmap::eval {

// Nearest-rank percentile of `sorted` (ascending): the smallest sample x
// such that at least `percent` % of the samples are <= x. With N samples the
// 1-based rank is ceil(percent / 100 * N), clamped to [1, N]; so percent 0
// gives the minimum and percent 100 the maximum, and the result is always
// one of the samples. Example: {10, 20, 30, 40}: p25 = 10, p50 = 20,
// p51 = 30, p100 = 40. Returns nullopt for an empty input.
// `percent` must be in [0, 100] (aborts otherwise: a programmer error).
// `sorted` must be ascending (checked in debug builds only).
std::optional<int64_t> NearestRankPercentile(std::span<const int64_t> sorted, double percent);

// Summary of one set of latency samples, microseconds.
struct LatencySummary {
  size_t count = 0;
  int64_t min_us = 0;
  int64_t max_us = 0;
  double mean_us = 0;
  // Nearest-rank percentiles (see NearestRankPercentile).
  int64_t p50_us = 0;
  int64_t p90_us = 0;
  int64_t p99_us = 0;
};

// Sorts `samples_us` and summarises it; nullopt when it is empty. Takes the
// vector by value: pass std::move(v) to sort in place without a copy.
std::optional<LatencySummary> Summarize(std::vector<int64_t> samples_us);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_LATENCY_STATS_H_
