#include "tools/eval/latency_stats.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "core/common/check.h"

namespace seekmap::eval {

std::optional<int64_t> NearestRankPercentile(std::span<const int64_t> sorted, double percent) {
  // Also catches NaN.
  SEEKMAP_CHECK(percent >= 0.0 && percent <= 100.0, "percent %g is outside [0, 100]", percent);
  assert(std::is_sorted(sorted.begin(), sorted.end()));
  if (sorted.empty()) return std::nullopt;
  const auto n = static_cast<double>(sorted.size());
  // percent * n first, then / 100: exact for integral percents and any
  // realistic n, so e.g. p70 of 10 samples is rank 7, not 8 from 0.7 * 10
  // rounding up. The epsilon absorbs the rounding of fractional percents.
  const double rank = std::ceil(percent * n / 100.0 - 1e-9);
  const auto index = static_cast<size_t>(std::clamp(rank, 1.0, n)) - 1;
  return sorted[index];
}

std::optional<LatencySummary> Summarize(std::vector<int64_t> samples_us) {
  if (samples_us.empty()) return std::nullopt;
  std::sort(samples_us.begin(), samples_us.end());
  LatencySummary s;
  s.count = samples_us.size();
  s.min_us = samples_us.front();
  s.max_us = samples_us.back();
  double sum = 0;
  for (const int64_t v : samples_us) sum += static_cast<double>(v);
  s.mean_us = sum / static_cast<double>(s.count);
  s.p50_us = *NearestRankPercentile(samples_us, 50);
  s.p90_us = *NearestRankPercentile(samples_us, 90);
  s.p99_us = *NearestRankPercentile(samples_us, 99);
  return s;
}

}  // namespace seekmap::eval
