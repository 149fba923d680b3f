#include "core/slam/probability_grid.h"

#include <cmath>

#include "gtest/gtest.h"

namespace seekmap::slam {
namespace {

TEST(ProbabilityGridTest, ValueProbabilityRoundTrip) {
  EXPECT_FLOAT_EQ(ValueToProbability(kUnknownValue), kMinProbability);
  EXPECT_FLOAT_EQ(ValueToProbability(1), kMinProbability);
  EXPECT_FLOAT_EQ(ValueToProbability(kMaxValue), kMaxProbability);
  for (float p : {0.1f, 0.3f, 0.5f, 0.77f, 0.9f}) {
    EXPECT_NEAR(ValueToProbability(ProbabilityToValue(p)), p, 1e-4);
  }
  EXPECT_EQ(ProbabilityToValue(0.0f), 1);
  EXPECT_EQ(ProbabilityToValue(1.0f), kMaxValue);
}

TEST(ProbabilityGridTest, LookupTableAppliesOdds) {
  const std::vector<uint16_t> hit = ComputeLookupTableToApplyOdds(Odds(0.55f));
  // Unknown -> p_hit.
  EXPECT_NEAR(ValueToProbability(hit[kUnknownValue]), 0.55f, 1e-4);
  EXPECT_GE(hit[kUnknownValue], kUpdateMarker);
  // 0.55 twice -> odds(0.55)^2.
  const uint16_t once = hit[kUnknownValue] - kUpdateMarker;
  const float expected = ProbabilityFromOdds(Odds(0.55f) * Odds(0.55f));
  EXPECT_NEAR(ValueToProbability(hit[once]), expected, 1e-4);
  // Saturation at kMaxProbability.
  EXPECT_EQ(hit[kMaxValue] - kUpdateMarker, kMaxValue);
}

TEST(ProbabilityGridTest, GrowKeepsWorldPositionOfCells) {
  ProbabilityGrid grid(0.05, Eigen::Vector2f::Zero(), 10);
  const Eigen::Vector2f point(0.12f, -0.07f);
  grid.SetProbability(grid.CellIndex(point), 0.8f);
  grid.GrowToInclude(Eigen::Vector2f(-3.f, -1.f), Eigen::Vector2f(2.f, 4.f));
  EXPECT_GE(grid.width(), 100);
  EXPECT_NEAR(grid.GetProbability(grid.CellIndex(point)), 0.8f, 1e-4);
  EXPECT_EQ(grid.NumKnownCells(), 1);
  EXPECT_TRUE(grid.Contains(grid.CellIndex(Eigen::Vector2f(-3.f, 4.f))));
}

TEST(ProbabilityGridTest, InsertMarksHitsAndFreeSpaceOncePerInsertion) {
  ProbabilityGrid grid(0.05, Eigen::Vector2f::Zero(), 20);
  const RangeDataInserter inserter{RangeDataInserterOptions{}};
  RangeData data;
  data.origin = Eigen::Vector2f(0.01f, 0.01f);
  // Two returns in the same cell: still one hit update.
  data.returns = {{2.01f, 0.01f}, {2.02f, 0.02f}};
  data.misses = {{0.01f, -1.01f}};
  inserter.Insert(data, &grid);
  EXPECT_NEAR(grid.GetProbability(grid.CellIndex({2.01f, 0.01f})), 0.55f, 1e-3);
  EXPECT_NEAR(grid.GetProbability(grid.CellIndex({1.0f, 0.01f})), 0.49f, 1e-3);
  EXPECT_NEAR(grid.GetProbability(grid.CellIndex({0.01f, 0.01f})), 0.49f, 1e-3);
  // Miss rays include their end cell; cells behind a return stay unknown.
  EXPECT_NEAR(grid.GetProbability(grid.CellIndex({0.01f, -1.01f})), 0.49f, 1e-3);
  EXPECT_FALSE(grid.IsKnown(grid.CellIndex({2.2f, 0.01f})));
  // A straight 2 m ray crosses exactly 40 cells + the hit cell; the miss
  // ray 21 + 1 cells, sharing the origin cell.
  EXPECT_EQ(grid.NumKnownCells(), 41 + 21);
  inserter.Insert(data, &grid);
  EXPECT_NEAR(grid.GetProbability(grid.CellIndex({2.01f, 0.01f})),
              ProbabilityFromOdds(Odds(0.55f) * Odds(0.55f)), 1e-3);
}

TEST(ProbabilityGridTest, DiagonalRayVisitsConnectedCells) {
  ProbabilityGrid grid(0.1, Eigen::Vector2f::Zero(), 10);
  const RangeDataInserter inserter{RangeDataInserterOptions{}};
  RangeData data;
  data.origin = Eigen::Vector2f(0.05f, 0.05f);
  data.returns = {{1.37f, 0.83f}};
  inserter.Insert(data, &grid);
  // Amanatides-Woo visits |dx| + |dy| cells before the end cell.
  EXPECT_EQ(grid.NumKnownCells(), 13 + 8 + 1);
}

TEST(ProbabilityGridTest, BicubicInterpolationMatchesCellsAndGradient) {
  ProbabilityGrid grid(0.05, Eigen::Vector2f::Zero(), 40);
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) {
      grid.SetProbability({i, j}, 0.1f + 0.8f * (0.5f + 0.5f * std::sin(0.3f * i + 0.2f * j)));
    }
  }
  const Eigen::Vector2f c = grid.CellCenter({20, 17});
  EXPECT_NEAR(InterpolateProbability(grid, c.x(), c.y(), nullptr, nullptr),
              grid.GetProbability({20, 17}), 1e-4);
  const double x = c.x() + 0.013, y = c.y() - 0.021, h = 1e-6;
  double dx, dy;
  InterpolateProbability(grid, x, y, &dx, &dy);
  const double nx = (InterpolateProbability(grid, x + h, y, nullptr, nullptr) -
                     InterpolateProbability(grid, x - h, y, nullptr, nullptr)) /
                    (2 * h);
  const double ny = (InterpolateProbability(grid, x, y + h, nullptr, nullptr) -
                     InterpolateProbability(grid, x, y - h, nullptr, nullptr)) /
                    (2 * h);
  EXPECT_NEAR(dx, nx, 1e-3);
  EXPECT_NEAR(dy, ny, 1e-3);
  // Far outside: kMinProbability, flat.
  EXPECT_NEAR(InterpolateProbability(grid, 100.0, 100.0, &dx, &dy), kMinProbability, 1e-6);
  EXPECT_NEAR(dx, 0.0, 1e-9);
}

}  // namespace
}  // namespace seekmap::slam

namespace seekmap::slam {
namespace {

TEST(ProbabilityGridCropTest, KeepsKnownCellsAtTheirPositions) {
  ProbabilityGrid grid(0.05, Eigen::Vector2f::Zero(), 100);
  grid.SetProbability(grid.CellIndex({0.52f, -0.31f}), 0.8f);
  grid.SetProbability(grid.CellIndex({-0.4f, 0.9f}), 0.2f);
  const Eigen::Vector2f a(0.52f, -0.31f), b(-0.4f, 0.9f);
  grid.CropToKnownCells(1);
  EXPECT_LT(grid.width(), 100);
  EXPECT_NEAR(grid.GetProbability(grid.CellIndex(a)), 0.8f, 1e-4);
  EXPECT_NEAR(grid.GetProbability(grid.CellIndex(b)), 0.2f, 1e-4);
  EXPECT_EQ(grid.NumKnownCells(), 2);
  // Known cells span about 19-20 x 25-26 cells, plus a margin cell each side.
  EXPECT_GE(grid.width(), 21);
  EXPECT_LE(grid.width(), 22);
  EXPECT_GE(grid.height(), 27);
  EXPECT_LE(grid.height(), 28);
}

}  // namespace
}  // namespace seekmap::slam
