#include "core/navgraph/wall_gaps.h"

#include <vector>

#include "gtest/gtest.h"

namespace seekmap::navgraph {
namespace {

// 8 x 4 m at 0.05 m, outer walls two cells thick.
OccupancyGrid EmptyGrid() {
  OccupancyGrid g;
  g.width = 160;
  g.height = 80;
  g.resolution_m = 0.05;
  g.free.assign(static_cast<size_t>(g.width) * g.height, 1);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (x < 2 || y < 2 || x >= g.width - 2 || y >= g.height - 2) g.free[y * g.width + x] = 0;
    }
  }
  return g;
}

void Block(OccupancyGrid* g, int x0, int y0, int x1, int y1) {
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) g->free[y * g->width + x] = 0;
  }
}

// Free components with the cuts' cells blocked, 4-connected.
int Components(OccupancyGrid g, const std::vector<DoorCut>& cuts) {
  for (const DoorCut& c : cuts) {
    const Eigen::Vector2d d = c.b - c.a;
    const int steps = static_cast<int>(d.norm() / (g.resolution_m / 3)) + 1;
    for (int s = 0; s <= steps; ++s) {
      const Eigen::Vector2d q = c.a + d * (static_cast<double>(s) / steps);
      const int cx = g.CellX(q.x()), cy = g.CellY(q.y());
      if (g.InBounds(cx, cy)) g.free[cy * g.width + cx] = 0;
    }
  }
  std::vector<int> seen(g.free.size(), 0), stack;
  int count = 0;
  for (size_t s = 0; s < g.free.size(); ++s) {
    if (!g.free[s] || seen[s]) continue;
    ++count;
    seen[s] = 1;
    stack.assign(1, static_cast<int>(s));
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int x = i % g.width, y = i / g.width;
      const int nb[4][2] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
      for (const auto& n : nb) {
        if (!g.IsFree(n[0], n[1]) || seen[n[1] * g.width + n[0]]) continue;
        seen[n[1] * g.width + n[0]] = 1;
        stack.push_back(n[1] * g.width + n[0]);
      }
    }
  }
  return count;
}

TEST(WallGapsTest, BrokenWallIsClosed) {
  OccupancyGrid g = EmptyGrid();
  // A wall along row 40, x 2..157, in pieces: 0.5 m of wall, 0.4 m gap
  // (wall fill about 55 %), one gap 1.5 m wide (a wide opening).
  for (int x = 2; x < 158; x += 18) Block(&g, x, 40, std::min(x + 9, 157), 41);
  Block(&g, 110, 40, 157, 41);
  for (int x = 80; x < 110; ++x) g.free[40 * g.width + x] = g.free[41 * g.width + x] = 1;
  ASSERT_EQ(Components(g, {}), 1);
  const std::vector<DoorCut> cuts = FindWallGaps(g);
  EXPECT_FALSE(cuts.empty());
  EXPECT_EQ(Components(g, cuts), 2);
}

TEST(WallGapsTest, GapWiderThanMaxGapStaysOpen) {
  OccupancyGrid g = EmptyGrid();
  Block(&g, 2, 40, 60, 41);
  Block(&g, 110, 40, 157, 41);  // 2.5 m gap between the two pieces
  WallGapOptions o;
  o.max_gap_m = 2.0;
  EXPECT_EQ(Components(g, FindWallGaps(g, o)), 1);
  o.max_gap_m = 2.6;
  EXPECT_EQ(Components(g, FindWallGaps(g, o)), 2);
}

TEST(WallGapsTest, SparseClutterAndThickBlocksAreNoWalls) {
  OccupancyGrid g = EmptyGrid();
  // Chair legs along a row: 2 cells every 20 (10 % fill).
  for (int x = 4; x < 156; x += 20) Block(&g, x, 30, x + 1, 31);
  // A row of thick cabinets (1 m deep) with 0.3 m gaps.
  for (int x = 4; x < 150; x += 26) Block(&g, x, 50, x + 19, 69);
  EXPECT_TRUE(FindWallGaps(g).empty());
}

TEST(WallGapsTest, OuterBoundaryGivesNoCuts) {
  // The map's ragged edge: obstacles with free space on one side only.
  OccupancyGrid g = EmptyGrid();
  for (int x = 2; x < 158; x += 7) Block(&g, x, 2, x + 2, 4);
  EXPECT_TRUE(FindWallGaps(g).empty());
}

}  // namespace
}  // namespace seekmap::navgraph
