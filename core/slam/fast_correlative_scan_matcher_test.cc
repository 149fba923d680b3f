#include "core/slam/fast_correlative_scan_matcher.h"

#include <algorithm>
#include <random>
#include <vector>

#include "core/slam/testing/synthetic_room.h"
#include "gtest/gtest.h"

namespace seekmap::slam {
namespace {

class FastMatcherTest : public ::testing::Test {
 protected:
  FastMatcherTest() : grid_(testing::MakeRoomGrid()) {}

  PointCloud ScanPoints(const Rigid2& pose) const {
    return ToRangeData(testing::SimulateScan(pose, testing::RoomSegments()), RangeDataOptions{})
        .returns;
  }

  ProbabilityGrid grid_;
};

TEST_F(FastMatcherTest, FindsTheTruePoseFarFromTheInitialGuess) {
  const Rigid2 truth{0.3, -0.4, 0.2};
  const PointCloud points = ScanPoints(truth);
  FastCorrelativeScanMatcherOptions options;
  options.linear_search_window_m = 2.0;
  options.angular_search_window_rad = 0.5;
  const FastCorrelativeScanMatcher matcher(grid_, options);
  // 1.1 m and 20 degrees off: far outside any local matcher's basin.
  const Rigid2 initial{truth.x + 0.8, truth.y - 0.75, truth.theta - 0.35};
  auto result = matcher.Match(initial, points);
  ASSERT_TRUE(result.has_value());
  EXPECT_NEAR(result->pose.x, truth.x, 0.06);
  EXPECT_NEAR(result->pose.y, truth.y, 0.06);
  EXPECT_NEAR(result->pose.theta, truth.theta, 0.02);
  EXPECT_GT(result->score, 0.7);
}

TEST_F(FastMatcherTest, BranchAndBoundEqualsExhaustiveSearch) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> off(-0.4, 0.4);
  FastCorrelativeScanMatcherOptions options;
  options.linear_search_window_m = 0.5;
  options.angular_search_window_rad = 0.15;
  options.branch_and_bound_depth = 4;
  options.min_score = 0.3;
  const FastCorrelativeScanMatcher matcher(grid_, options);
  for (int trial = 0; trial < 3; ++trial) {
    const Rigid2 truth{off(rng), off(rng), off(rng)};
    const PointCloud points = ScanPoints(truth);
    const Rigid2 initial{truth.x + 0.2, truth.y - 0.1, truth.theta + 0.05};
    auto fast = matcher.Match(initial, points);
    auto slow = matcher.MatchExhaustive(initial, points);
    ASSERT_TRUE(fast.has_value());
    ASSERT_TRUE(slow.has_value());
    // The bound is exact: same best score (poses may differ only on ties).
    EXPECT_DOUBLE_EQ(fast->score, slow->score) << "trial " << trial;
  }
}

TEST_F(FastMatcherTest, RejectsScansBelowMinScore) {
  // A scan of a different room does not match this one well.
  std::vector<testing::Segment> other = {{{-1, -1}, {1, -1}}, {{1, -1}, {1, 1}}};
  const PointCloud points =
      ToRangeData(testing::SimulateScan({0, 0, 0}, other), RangeDataOptions{}).returns;
  FastCorrelativeScanMatcherOptions options;
  options.linear_search_window_m = 1.0;
  options.min_score = 0.8;
  const FastCorrelativeScanMatcher matcher(grid_, options);
  EXPECT_FALSE(matcher.Match({0, 0, 0}, points).has_value());
  EXPECT_FALSE(matcher.Match({0, 0, 0}, PointCloud{}).has_value());
}

// Two copies of the room, 12 m apart, in one grid: a scan taken in either
// matches both.
ProbabilityGrid TwinRoomsGrid() {
  ProbabilityGrid grid(0.05, Eigen::Vector2f::Zero());
  const RangeDataInserter inserter{RangeDataInserterOptions{}};
  const auto segments = testing::RoomSegments();
  for (const Rigid2& offset : {Rigid2{0.0, 0.0, 0.0}, Rigid2{12.0, 0.0, 0.0}}) {
    for (int round = 0; round < 8; ++round) {
      for (const Rigid2& pose : {Rigid2{0.0, 0.0, 0.0}, Rigid2{-2.5, 0.5, 0.3},
                                 Rigid2{2.5, -1.0, -0.5}, Rigid2{0.5, 1.5, 1.0}}) {
        const RangeData data =
            ToRangeData(testing::SimulateScan(pose, segments), RangeDataOptions{});
        inserter.Insert(TransformRangeData(data, offset * pose), &grid);
      }
    }
  }
  return grid;
}

TEST(FastMatcherMatchAllTest, FindsBothLookAlikePlacesBestFirst) {
  const ProbabilityGrid grid = TwinRoomsGrid();
  FastCorrelativeScanMatcherOptions options;
  options.linear_search_window_m = 10.0;
  options.angular_search_window_rad = M_PI;
  options.branch_and_bound_depth = 8;
  options.min_score = 0.6;
  const FastCorrelativeScanMatcher matcher(grid, options);
  const Rigid2 truth{0.3, -0.4, 0.2};
  const PointCloud points =
      ToRangeData(testing::SimulateScan(truth, testing::RoomSegments()), RangeDataOptions{})
          .returns;
  const Rigid2 centre{6.0, 0.0, 0.0};
  const std::vector<FastMatchResult> all = matcher.MatchAll(centre, points, 4, 1.0, 0.35);
  ASSERT_GE(all.size(), 2u);
  // Both rooms, best first, no two within the separation.
  for (size_t i = 1; i < all.size(); ++i) EXPECT_GE(all[i - 1].score, all[i].score);
  std::vector<double> xs;
  for (const FastMatchResult& r : all) {
    if (r.score > all.front().score - 0.05) xs.push_back(r.pose.x);
  }
  ASSERT_EQ(xs.size(), 2u);
  std::sort(xs.begin(), xs.end());
  EXPECT_NEAR(xs[0], truth.x, 0.1);
  EXPECT_NEAR(xs[1], truth.x + 12.0, 0.1);
  // The best is Match()'s.
  const std::optional<FastMatchResult> best = matcher.Match(centre, points);
  ASSERT_TRUE(best.has_value());
  EXPECT_DOUBLE_EQ(all.front().score, best->score);
  // One result: the best only.
  const std::vector<FastMatchResult> one = matcher.MatchAll(centre, points, 1, 1.0, 0.35);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_DOUBLE_EQ(one.front().score, best->score);
}

TEST(FastMatcherOptionsTest, Validation) {
  std::string error;
  FastCorrelativeScanMatcherOptions options;
  EXPECT_TRUE(options.IsValid(&error));
  options.branch_and_bound_depth = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("branch_and_bound_depth"), std::string::npos);
  options = {};
  options.min_score = 0.95;
  EXPECT_FALSE(options.IsValid(&error));
}

}  // namespace
}  // namespace seekmap::slam
