#include "core/mapping/map_consistency.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/slam/testing/synthetic_room.h"
#include "gtest/gtest.h"

namespace seekmap::mapping {
namespace {

using slam::testing::Segment;

// A corridor 2 m wide around a 16 m x 6 m block.
std::vector<Segment> LoopCorridor() {
  std::vector<Segment> s;
  auto box = [&s](double x0, double y0, double x1, double y1) {
    s.push_back({{x0, y0}, {x1, y0}});
    s.push_back({{x1, y0}, {x1, y1}});
    s.push_back({{x1, y1}, {x0, y1}});
    s.push_back({{x0, y1}, {x0, y0}});
  };
  box(-10.0, -5.0, 10.0, 5.0);
  box(-8.0, -3.0, 8.0, 3.0);
  return s;
}

// The corridor's centre line (a 18 m x 8 m rectangle) at `s` metres from
// its south-west corner, counter-clockwise, facing along it.
Rigid2 AlongLoop(double s) {
  const double a = 18.0, b = 8.0;
  s = std::fmod(s, 2.0 * (a + b));
  if (s < a) return {-9.0 + s, -4.0, 0.0};
  s -= a;
  if (s < b) return {9.0, -4.0 + s, M_PI / 2};
  s -= b;
  if (s < a) return {9.0 - s, 4.0, M_PI};
  s -= a;
  return {-9.0, 4.0 - s, -M_PI / 2};
}

// Two laps at 0.5 m/s, a scan every 0.5 s. `second_lap_error` is applied
// to the map-frame poses of the second lap (the scans are the true ones):
// what a wrong loop closure does.
FrozenMap TwoLaps(const Rigid2& second_lap_error) {
  const auto world = LoopCorridor();
  FrozenMap map;
  const double lap_m = 52.0;
  for (int k = 0; k * 0.25 < 2.0 * lap_m; ++k) {
    const double s = 0.25 * k;
    const Rigid2 truth = AlongLoop(s);
    FrozenMapNode& node = map.nodes.emplace_back();
    node.timestamp_s = 0.5 * k;
    node.pose = s >= lap_m ? second_lap_error * truth : truth;
    node.range_data = slam::ToRangeData(slam::testing::SimulateScan(truth, world, 180, 0.0),
                                        slam::RangeDataOptions{});
  }
  return map;
}

TEST(MapConsistencyTest, AConsistentMapHasNoContradictions) {
  const MapConsistency c = EvaluateConsistency(TwoLaps(Rigid2()), MapConsistencyOptions{});
  EXPECT_FALSE(c.too_large);
  EXPECT_EQ(c.blocks, 7);  // 208 s in blocks of 30 s
  EXPECT_GT(c.agreeing, 10000);
  EXPECT_LT(c.contradiction_ratio, 0.01);
}

TEST(MapConsistencyTest, ASecondLapTurnedByAWrongClosureContradictsTheFirst) {
  const MapConsistency c =
      EvaluateConsistency(TwoLaps(Rigid2(0.0, 0.0, 5.0 * M_PI / 180.0)), MapConsistencyOptions{});
  EXPECT_GT(c.contradiction_ratio, 0.15);
  ASSERT_GE(c.worst_block, 0);
  EXPECT_GT(c.worst_block_ratio, 0.25);
}

TEST(MapConsistencyTest, AShiftAlongNothingItCanSeeIsNotTested) {
  // One lap only: nothing is seen at two times far apart, nothing is tested.
  FrozenMap map = TwoLaps(Rigid2());
  map.nodes.resize(60);  // 30 s: one block
  const MapConsistency c = EvaluateConsistency(map, MapConsistencyOptions{});
  EXPECT_EQ(c.blocks, 1);
  EXPECT_EQ(c.agreeing + c.contradicting, 0);
  EXPECT_EQ(c.worst_block, -1);
  EXPECT_EQ(c.contradiction_ratio, 0.0);
}

TEST(MapConsistencyTest, NodeOrderAndNonFiniteNodesDoNotMatter) {
  const FrozenMap map = TwoLaps(Rigid2(0.0, 0.0, 0.05));
  FrozenMap shuffled = map;
  std::reverse(shuffled.nodes.begin(), shuffled.nodes.end());
  shuffled.nodes.push_back(shuffled.nodes.front());
  shuffled.nodes.back().pose.x = std::nan("");
  const MapConsistency a = EvaluateConsistency(map, MapConsistencyOptions{});
  const MapConsistency b = EvaluateConsistency(shuffled, MapConsistencyOptions{});
  EXPECT_EQ(a.agreeing, b.agreeing);
  EXPECT_EQ(a.contradicting, b.contradicting);
}

TEST(MapConsistencyTest, AMapBeyondTheBoundIsNotEvaluated) {
  FrozenMap map = TwoLaps(Rigid2());
  map.nodes.back().pose.x = 1e7;
  const MapConsistency c = EvaluateConsistency(map, MapConsistencyOptions{});
  EXPECT_TRUE(c.too_large);
  EXPECT_EQ(c.blocks, 0);
}

TEST(MapConsistencyTest, OptionsNameTheBadField) {
  MapConsistencyOptions options;
  options.block_duration_s = 0.0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error.rfind("block_duration_s:", 0), 0u) << error;
}

}  // namespace
}  // namespace seekmap::mapping
