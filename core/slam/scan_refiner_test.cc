#include "core/slam/scan_refiner.h"

#include <cmath>

#include "core/slam/testing/synthetic_room.h"
#include "gtest/gtest.h"

namespace seekmap::slam {
namespace {

TEST(ScanRefinerTest, ConvergesToTruthFromNearbyStart) {
  const ProbabilityGrid grid = testing::MakeRoomGrid();
  const Rigid2 truth{-0.7, 0.4, -0.3};
  const PointCloud points =
      ToRangeData(testing::SimulateScan(truth, testing::RoomSegments()), RangeDataOptions{})
          .returns;
  ScanRefinerOptions options;
  options.translation_weight = 0.0;  // No prior: the grid alone decides.
  options.rotation_weight = 0.0;
  const ScanRefiner refiner(options);
  const Rigid2 start{truth.x + 0.04, truth.y - 0.03, truth.theta + 0.03};
  ScanRefinerSummary summary;
  const Rigid2 refined = refiner.Refine(start, start, points, grid, &summary);
  EXPECT_NEAR(refined.x, truth.x, 0.01);
  EXPECT_NEAR(refined.y, truth.y, 0.01);
  EXPECT_NEAR(refined.theta, truth.theta, 0.005);
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_GT(summary.num_iterations, 0);
}

TEST(ScanRefinerTest, StrongPriorHoldsThePose) {
  const ProbabilityGrid grid = testing::MakeRoomGrid();
  const Rigid2 truth{0.3, 0.2, 0.1};
  const PointCloud points =
      ToRangeData(testing::SimulateScan(truth, testing::RoomSegments()), RangeDataOptions{})
          .returns;
  ScanRefinerOptions options;
  options.translation_weight = 1e4;
  options.rotation_weight = 1e4;
  const ScanRefiner refiner(options);
  const Rigid2 prior{truth.x + 0.04, truth.y, truth.theta};
  const Rigid2 refined = refiner.Refine(prior, prior, points, grid);
  EXPECT_NEAR(refined.x, prior.x, 1e-3);
  EXPECT_NEAR(refined.theta, prior.theta, 1e-4);
}

TEST(ScanRefinerTest, NeverIncreasesCost) {
  const ProbabilityGrid grid = testing::MakeRoomGrid();
  const Rigid2 truth{0.0, 0.0, 0.0};
  const PointCloud points =
      ToRangeData(testing::SimulateScan(truth, testing::RoomSegments()), RangeDataOptions{})
          .returns;
  const ScanRefiner refiner{ScanRefinerOptions{}};
  // Far off: may not converge, but must not get worse.
  const Rigid2 start{0.5, -0.4, 0.5};
  ScanRefinerSummary summary;
  refiner.Refine(start, start, points, grid, &summary);
  EXPECT_LE(summary.final_cost, summary.initial_cost);
}

}  // namespace
}  // namespace seekmap::slam
