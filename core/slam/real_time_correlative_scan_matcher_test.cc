#include "core/slam/real_time_correlative_scan_matcher.h"

#include <cmath>

#include "core/slam/testing/synthetic_room.h"
#include "gtest/gtest.h"

namespace seekmap::slam {
namespace {

class CorrelativeMatcherTest : public ::testing::Test {
 protected:
  CorrelativeMatcherTest() : grid_(testing::MakeRoomGrid()) {
    const auto scan = testing::SimulateScan(truth_, testing::RoomSegments());
    points_ = ToRangeData(scan, RangeDataOptions{}).returns;
  }

  const Rigid2 truth_{0.8, -0.6, 0.4};
  ProbabilityGrid grid_;
  PointCloud points_;
};

TEST_F(CorrelativeMatcherTest, RecoversKnownOffset) {
  RealTimeCorrelativeScanMatcher matcher{RealTimeCorrelativeScanMatcherOptions{}};
  const Rigid2 initial{truth_.x + 0.1, truth_.y - 0.08, truth_.theta + 0.12};
  const ScanMatchResult result = matcher.Match(initial, points_, grid_);
  EXPECT_NEAR(result.pose.x, truth_.x, 0.03);
  EXPECT_NEAR(result.pose.y, truth_.y, 0.03);
  EXPECT_NEAR(result.pose.theta, truth_.theta, 0.01);
  EXPECT_GT(result.mean_probability, 0.7);
  EXPECT_GT(result.num_candidates, 1000);
}

TEST_F(CorrelativeMatcherTest, FastAndExhaustiveAgree) {
  RealTimeCorrelativeScanMatcher matcher{RealTimeCorrelativeScanMatcherOptions{}};
  for (const Rigid2& error :
       {Rigid2{0.1, -0.08, 0.12}, Rigid2{-0.05, 0.1, -0.2}, Rigid2{0.0, 0.0, 0.0}}) {
    const Rigid2 initial{truth_.x + error.x, truth_.y + error.y, truth_.theta + error.theta};
    const ScanMatchResult fast = matcher.Match(initial, points_, grid_);
    const ScanMatchResult exhaustive = matcher.MatchExhaustive(initial, points_, grid_);
    EXPECT_EQ(fast.num_candidates, exhaustive.num_candidates);
    EXPECT_NEAR(fast.score, exhaustive.score, 0.01);
    EXPECT_NEAR(fast.pose.x, exhaustive.pose.x, 0.051);
    EXPECT_NEAR(fast.pose.y, exhaustive.pose.y, 0.051);
    EXPECT_NEAR(fast.pose.theta, exhaustive.pose.theta, 0.005);
  }
}

TEST_F(CorrelativeMatcherTest, WindowPartlyOutsideGridUsesCheckedPath) {
  // A small grid covering only part of the room: the fast path must fall
  // back to bounds-checked lookups and still agree with the baseline.
  ProbabilityGrid small(0.05, Eigen::Vector2f(0.8f, -0.6f), 40);
  const RangeDataInserter inserter{RangeDataInserterOptions{}};
  RangeData data;
  data.returns = points_;
  for (int k = 0; k < 5; ++k) {
    // Insert without growing beyond what the points need.
    inserter.Insert(TransformRangeData(data, truth_), &small);
  }
  RealTimeCorrelativeScanMatcher matcher{RealTimeCorrelativeScanMatcherOptions{}};
  const PointCloud far = {{30.f, 0.f}, {0.5f, 0.2f}};
  const ScanMatchResult fast = matcher.Match(truth_, far, small);
  const ScanMatchResult exhaustive = matcher.MatchExhaustive(truth_, far, small);
  EXPECT_NEAR(fast.score, exhaustive.score, 0.01);
}

TEST(CorrelativeMatcherOptionsTest, Validation) {
  RealTimeCorrelativeScanMatcherOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.angular_search_window_rad = -1.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("angular_search_window_rad"), std::string::npos);
}

}  // namespace
}  // namespace seekmap::slam
