#include "core/mapping/loop_closure_verification.h"

#include <string>

#include "gtest/gtest.h"

namespace seekmap::mapping {
namespace {

TEST(DriftGateTest, AllowsDriftThatGrowsWithTravel) {
  const LoopClosureVerificationOptions options;
  // 0.1 m + 3 % of the travel, 3 sigmas: 0.3 m at once, 3.3 m after 33 m.
  EXPECT_TRUE(WithinDriftGate(Rigid2{0.25, 0.0, 0.0}, 0.0, options));
  EXPECT_FALSE(WithinDriftGate(Rigid2{0.35, 0.0, 0.0}, 0.0, options));
  EXPECT_FALSE(WithinDriftGate(Rigid2{2.5, 0.0, 0.0}, 10.0, options));
  EXPECT_TRUE(WithinDriftGate(Rigid2{2.5, 0.0, 0.0}, 30.0, options));
  // 1 deg + 0.1 deg per metre: 3 deg at once, 9 deg after 20 m.
  EXPECT_FALSE(WithinDriftGate(Rigid2{0.0, 0.0, 5.0 * M_PI / 180.0}, 5.0, options));
  EXPECT_TRUE(WithinDriftGate(Rigid2{0.0, 0.0, -8.0 * M_PI / 180.0}, 20.0, options));
  // Angles are compared wrapped.
  EXPECT_TRUE(WithinDriftGate(Rigid2{0.0, 0.0, 2.0 * M_PI + 0.01}, 0.0, options));
}

TEST(DriftGateTest, SmallInnovationsNeedNoCorroboration) {
  const LoopClosureVerificationOptions options;
  EXPECT_TRUE(IsImmediate(Rigid2{0.2, -0.1, 0.01}, options));
  EXPECT_FALSE(IsImmediate(Rigid2{0.4, 0.0, 0.0}, options));
  EXPECT_FALSE(IsImmediate(Rigid2{0.0, 0.0, 0.05}, options));
}

TEST(TravelGraphTest, DistanceFollowsTheTrajectoryUntilAClosureShortensIt) {
  TravelGraph graph;
  // Ten submaps, one every 10 m of travel.
  for (int s = 0; s < 10; ++s) graph.AddSubmap(s, 10.0 * s);
  // A node at 95 m in submaps 8 and 9, back near where submap 1 began.
  EXPECT_DOUBLE_EQ(graph.Distance(95.0, {8, 9}, 1), 85.0);
  EXPECT_DOUBLE_EQ(graph.Distance(95.0, {8, 9}, 9), 5.0);
  // An earlier closure joined submap 7 to submap 2: the way round is shorter.
  graph.Join(7, 2);
  graph.Join(2, 7);  // idempotent
  EXPECT_DOUBLE_EQ(graph.Distance(95.0, {8, 9}, 1), 25.0 + 10.0);
  EXPECT_DOUBLE_EQ(graph.Distance(95.0, {8, 9}, 2), 25.0);
  // A node's own submap is at the travel since its first node.
  EXPECT_DOUBLE_EQ(graph.Distance(12.0, {1}, 1), 2.0);
}

TEST(LoopClosureVerificationOptionsTest, DefaultsAreValidAndBadFieldsAreNamed) {
  LoopClosureVerificationOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.gate_sigmas = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error.rfind("gate_sigmas:", 0), 0u) << error;
  options = {};
  options.min_agreeing_neighbours = 5;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error.rfind("min_agreeing_neighbours:", 0), 0u) << error;
  options = {};
  options.drift_translation_per_m = -1.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error.rfind("drift_translation_per_m:", 0), 0u) << error;
}

}  // namespace
}  // namespace seekmap::mapping
