#include "core/navgraph/wall_frame.h"

#include <cmath>
#include <vector>

#include "core/navgraph/grid_doorways.h"
#include "gtest/gtest.h"

namespace seekmap::navgraph {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Two 3 x 3 m rooms side by side (local frame u, v), walls 0.15 m, a
// 0.8 m doorway in the middle wall at u = 3, v in [1.1, 1.9]; placed with
// its origin at (4, 4) turned by `angle`, on a 14 x 14 m grid at 0.05 m.
bool FreeLocal(double u, double v) {
  if (u <= 0.0 || v <= 0.0 || u >= 6.0 || v >= 3.0) return false;
  if (u < 0.15 || v < 0.15 || u > 5.85 || v > 2.85) return false;  // outer walls
  if (std::abs(u - 3.0) < 0.075 && (v < 1.1 || v > 1.9)) return false;
  return true;
}

FreeSpaceGrid TurnedRooms(double angle) {
  FreeSpaceGrid g;
  g.width = g.height = 280;
  g.resolution_m = 0.05;
  g.free.assign(280 * 280, 0);
  const double c = std::cos(angle), s = std::sin(angle);
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      const double x = (cx + 0.5) * 0.05 - 4.0, y = (cy + 0.5) * 0.05 - 4.0;
      g.free[cy * g.width + cx] = FreeLocal(c * x + s * y, -s * x + c * y) ? 1 : 0;
    }
  }
  return g;
}

Eigen::Vector2d DoorCentre(double angle) {
  return Eigen::Vector2d(4.0 + std::cos(angle) * 3.0 - std::sin(angle) * 1.5,
                         4.0 + std::sin(angle) * 3.0 + std::cos(angle) * 1.5);
}

// Cuts whose middle lies within 0.15 m of p.
int CutsNear(const std::vector<DoorCut>& cuts, const Eigen::Vector2d& p) {
  int n = 0;
  for (const DoorCut& cut : cuts) n += (0.5 * (cut.a + cut.b) - p).norm() < 0.15 ? 1 : 0;
  return n;
}

TEST(WallFrameTest, FindsTheWallDirection) {
  for (double deg : {0.0, 10.0, 30.0, -25.0, 44.0}) {
    const FreeSpaceGrid g = TurnedRooms(deg * kDeg);
    EXPECT_NEAR(DominantWallAngle(g) / kDeg, deg, 1.0) << deg;
  }
  // 60 degrees is 60 - 90 = -30 modulo the right angle.
  EXPECT_NEAR(DominantWallAngle(TurnedRooms(60.0 * kDeg)) / kDeg, -30.0, 1.0);
  EXPECT_EQ(DominantWallAngle(FreeSpaceGrid()), 0.0);
}

TEST(WallFrameTest, AxisAlignedGridIsUsedAsItIs) {
  const FreeSpaceGrid g = TurnedRooms(0.0);
  const WallFrame frame(g);
  EXPECT_FALSE(frame.rotated());
  EXPECT_EQ(&frame.grid(), &g);
  EXPECT_EQ(CutsNear(FindGridDoorways(g), DoorCentre(0.0)), 1);
}

TEST(WallFrameTest, DoorwayOfATurnedMapIsFoundInTheWallFrame) {
  const double angle = 30.0 * kDeg;
  const FreeSpaceGrid g = TurnedRooms(angle);
  // Along rows and columns the turned doorway is no narrowing.
  EXPECT_EQ(CutsNear(FindGridDoorways(g), DoorCentre(angle)), 0);
  const WallFrame frame(g);
  ASSERT_TRUE(frame.rotated());
  const std::vector<DoorCut> cuts = frame.ToMap(FindGridDoorways(frame.grid()));
  ASSERT_EQ(CutsNear(cuts, DoorCentre(angle)), 1);
  for (const DoorCut& cut : cuts) {
    if ((0.5 * (cut.a + cut.b) - DoorCentre(angle)).norm() >= 0.15) continue;
    // Across the doorway: along the wall (local v), about 0.8 m long.
    const Eigen::Vector2d along = (cut.b - cut.a).normalized();
    EXPECT_GT(std::abs(along.dot(Eigen::Vector2d(-std::sin(angle), std::cos(angle)))), 0.99);
    EXPECT_NEAR((cut.b - cut.a).norm(), 0.75, 0.15);
  }
}

TEST(WallFrameTest, TurnedGridMapsBackOntoTheInput) {
  const FreeSpaceGrid g = TurnedRooms(20.0 * kDeg);
  const WallFrame frame(g);
  ASSERT_TRUE(frame.rotated());
  const FreeSpaceGrid& t = frame.grid();
  // Every turned cell is free exactly when the input cell under it is.
  int checked = 0;
  for (int cy = 0; cy < t.height; cy += 7) {
    for (int cx = 0; cx < t.width; cx += 7) {
      const Eigen::Vector2d p = frame.ToMap(
          {t.origin_x_m + (cx + 0.5) * t.resolution_m, t.origin_y_m + (cy + 0.5) * t.resolution_m});
      EXPECT_EQ(t.IsFree(cx, cy), g.IsFree(g.CellX(p.x()), g.CellY(p.y())));
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
  // Nothing is lost: the free area is kept to within a few percent.
  const auto free_cells = [](const FreeSpaceGrid& grid) {
    int n = 0;
    for (uint8_t v : grid.free) n += v != 0;
    return n;
  };
  EXPECT_NEAR(free_cells(t), free_cells(g), 0.03 * free_cells(g));
}

}  // namespace
}  // namespace seekmap::navgraph
