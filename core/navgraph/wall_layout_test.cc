#include "core/navgraph/wall_layout.h"

#include <vector>

#include "gtest/gtest.h"

namespace seekmap::navgraph {
namespace {

// w x h cells at 0.05 m, outer walls two cells thick, the rest free.
OccupancyGrid Box(int w, int h) {
  OccupancyGrid g;
  g.width = w;
  g.height = h;
  g.resolution_m = 0.05;
  g.free.assign(static_cast<size_t>(w) * h, 1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (x < 2 || y < 2 || x >= w - 2 || y >= h - 2) g.free[y * w + x] = 0;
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

// Two 6 x 7 m rooms side by side; the wall between them (two cells thick,
// 7 m) has a 1 m door gap and a 0.6 m break: one wall line bridging both,
// so the layout has two rooms and its cut closes the gaps.
TEST(WallLayoutTest, ADoorInALongWallSeparatesTwoRooms) {
  OccupancyGrid g = Box(244, 144);
  Block(&g, 121, 0, 122, 143);
  for (int y = 60; y < 80; ++y) g.free[y * g.width + 121] = g.free[y * g.width + 122] = 1;
  for (int y = 100; y < 112; ++y) g.free[y * g.width + 121] = g.free[y * g.width + 122] = 1;
  ASSERT_EQ(Components(g, {}), 1);
  const WallLayout layout = FindWallLayout(g);
  int rooms = 0;
  for (int32_t r : layout.room) rooms = std::max(rooms, r + 1);
  EXPECT_EQ(rooms, 2);
  ASSERT_FALSE(layout.cuts.empty());
  EXPECT_EQ(Components(g, layout.cuts), 2);
}

// One 10 x 7 m room with furniture: tables, a 2 m shelf row, chairs. None
// of it forms a 5 m wall line: one layout room, no cut.
TEST(WallLayoutTest, FurnitureDoesNotSplitARoom) {
  OccupancyGrid g = Box(204, 144);
  Block(&g, 30, 30, 60, 45);    // table 1.5 x 0.75 m
  Block(&g, 100, 80, 130, 95);  // table
  Block(&g, 20, 110, 60, 118);  // shelf row 2 m
  Block(&g, 150, 20, 156, 26);  // chairs
  Block(&g, 160, 100, 166, 106);
  const WallLayout layout = FindWallLayout(g);
  int rooms = 0;
  for (int32_t r : layout.room) rooms = std::max(rooms, r + 1);
  EXPECT_EQ(rooms, 1);
  EXPECT_TRUE(layout.cuts.empty());
}

// A wall with a 2.5 m opening (wider than max_gap, 1 m) and 2 m stubs: no
// line, so the two halves stay one layout room (an open plan).
TEST(WallLayoutTest, AWideOpeningWithShortStubsIsNoWall) {
  OccupancyGrid g = Box(244, 144);
  Block(&g, 121, 0, 122, 40);     // 2 m stub from the top wall
  Block(&g, 121, 103, 122, 143);  // 2 m stub from the bottom wall
  const WallLayout layout = FindWallLayout(g);
  int rooms = 0;
  for (int32_t r : layout.room) rooms = std::max(rooms, r + 1);
  EXPECT_EQ(rooms, 1);
  EXPECT_TRUE(layout.cuts.empty());
}

TEST(WallLayoutTest, EmptyGridGivesNothing) {
  const WallLayout layout = FindWallLayout(OccupancyGrid());
  EXPECT_TRUE(layout.cuts.empty());
  EXPECT_TRUE(layout.room.empty());
}

}  // namespace
}  // namespace seekmap::navgraph
