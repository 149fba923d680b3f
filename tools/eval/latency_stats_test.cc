#include "tools/eval/latency_stats.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::eval {
namespace {

using ::testing::Optional;

TEST(NearestRankPercentileTest, EmptyInputHasNoPercentile) {
  const std::vector<int64_t> empty;
  EXPECT_EQ(NearestRankPercentile(empty, 0), std::nullopt);
  EXPECT_EQ(NearestRankPercentile(empty, 50), std::nullopt);
  EXPECT_EQ(NearestRankPercentile(empty, 100), std::nullopt);
}

TEST(NearestRankPercentileTest, SingleSampleIsEveryPercentile) {
  const std::vector<int64_t> one = {42};
  for (const double p : {0.0, 1.0, 50.0, 99.9, 100.0}) {
    EXPECT_THAT(NearestRankPercentile(one, p), Optional(42)) << "p" << p;
  }
}

TEST(NearestRankPercentileTest, P0IsMinimumAndP100IsMaximum) {
  const std::vector<int64_t> v = {3, 5, 8, 13, 21};
  EXPECT_THAT(NearestRankPercentile(v, 0), Optional(3));
  EXPECT_THAT(NearestRankPercentile(v, 100), Optional(21));
}

TEST(NearestRankPercentileTest, FourSamples) {
  // Rank = ceil(p / 100 * 4).
  const std::vector<int64_t> v = {10, 20, 30, 40};
  EXPECT_THAT(NearestRankPercentile(v, 1), Optional(10));
  EXPECT_THAT(NearestRankPercentile(v, 25), Optional(10));
  EXPECT_THAT(NearestRankPercentile(v, 26), Optional(20));
  EXPECT_THAT(NearestRankPercentile(v, 50), Optional(20));
  EXPECT_THAT(NearestRankPercentile(v, 51), Optional(30));
  EXPECT_THAT(NearestRankPercentile(v, 75), Optional(30));
  EXPECT_THAT(NearestRankPercentile(v, 76), Optional(40));
}

TEST(NearestRankPercentileTest, IntegralPercentsOfTenSamplesAreExactRanks) {
  // 1..10: the p-th percentile for p = 10, 20, ..., 100 is exactly p / 10
  // (no off-by-one from floating-point products such as 0.7 * 10).
  std::vector<int64_t> v(10);
  std::iota(v.begin(), v.end(), 1);
  for (int p = 10; p <= 100; p += 10) {
    EXPECT_THAT(NearestRankPercentile(v, p), Optional(p / 10)) << "p" << p;
  }
  EXPECT_THAT(NearestRankPercentile(v, 11), Optional(2));
  EXPECT_THAT(NearestRankPercentile(v, 99), Optional(10));
}

TEST(NearestRankPercentileTest, OneHundredSamples) {
  std::vector<int64_t> v(100);
  std::iota(v.begin(), v.end(), 1);  // 1..100: percentile p is p itself.
  EXPECT_THAT(NearestRankPercentile(v, 50), Optional(50));
  EXPECT_THAT(NearestRankPercentile(v, 90), Optional(90));
  EXPECT_THAT(NearestRankPercentile(v, 99), Optional(99));
  EXPECT_THAT(NearestRankPercentile(v, 99.5), Optional(100));
  EXPECT_THAT(NearestRankPercentile(v, 0.5), Optional(1));
}

TEST(NearestRankPercentileTest, FractionalPercentOfLargeInput) {
  std::vector<int64_t> v(1000);
  std::iota(v.begin(), v.end(), 1);
  EXPECT_THAT(NearestRankPercentile(v, 99.9), Optional(999));
  EXPECT_THAT(NearestRankPercentile(v, 99.91), Optional(1000));
}

TEST(NearestRankPercentileTest, DuplicatesAreCounted) {
  const std::vector<int64_t> v = {1, 1, 1, 1, 9};
  EXPECT_THAT(NearestRankPercentile(v, 80), Optional(1));
  EXPECT_THAT(NearestRankPercentile(v, 81), Optional(9));
}

TEST(NearestRankPercentileDeathTest, PercentOutsideRangeAborts) {
  const std::vector<int64_t> v = {1, 2, 3};
  EXPECT_DEATH(NearestRankPercentile(v, -1), "outside \\[0, 100\\]");
  EXPECT_DEATH(NearestRankPercentile(v, 100.5), "outside \\[0, 100\\]");
}

TEST(SummarizeTest, EmptyInputHasNoSummary) { EXPECT_EQ(Summarize({}), std::nullopt); }

TEST(SummarizeTest, UnsortedInput) {
  const auto s = Summarize({40, 10, 30, 20});
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->count, 4u);
  EXPECT_EQ(s->min_us, 10);
  EXPECT_EQ(s->max_us, 40);
  EXPECT_DOUBLE_EQ(s->mean_us, 25.0);
  EXPECT_EQ(s->p50_us, 20);
  EXPECT_EQ(s->p90_us, 40);
  EXPECT_EQ(s->p99_us, 40);
}

TEST(SummarizeTest, ShuffledOneToThousandMatchesRanks) {
  std::vector<int64_t> v(1000);
  std::iota(v.begin(), v.end(), 1);
  std::mt19937 rng(1234);  // Seeded: the test is deterministic.
  std::shuffle(v.begin(), v.end(), rng);
  const auto s = Summarize(std::move(v));
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->count, 1000u);
  EXPECT_EQ(s->min_us, 1);
  EXPECT_EQ(s->max_us, 1000);
  EXPECT_DOUBLE_EQ(s->mean_us, 500.5);
  EXPECT_EQ(s->p50_us, 500);
  EXPECT_EQ(s->p90_us, 900);
  EXPECT_EQ(s->p99_us, 990);
}

}  // namespace
}  // namespace seekmap::eval
