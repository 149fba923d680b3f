#include "core/navgraph/wall_layout.h"

#include <algorithm>
#include <vector>

#include "core/navgraph/grid_test_util.h"
#include "gtest/gtest.h"

namespace seekmap::navgraph {
namespace {

using testing::Block;
using testing::Components;

FreeSpaceGrid Box(int w, int h) { return testing::WalledGrid(w, h); }

int LayoutRooms(const WallLayout& layout) {
  int rooms = 0;
  for (int32_t r : layout.room) rooms = std::max(rooms, r + 1);
  return rooms;
}

// Two 6 x 7 m rooms side by side; the wall between them (two cells thick,
// 7 m) has a 1 m door gap and a 0.6 m break: one wall line bridging both,
// so the layout has two rooms and its cut closes the gaps.
TEST(WallLayoutTest, ADoorInALongWallSeparatesTwoRooms) {
  FreeSpaceGrid g = Box(244, 144);
  Block(&g, 121, 0, 122, 143);
  for (int y = 60; y < 80; ++y) g.free[y * g.width + 121] = g.free[y * g.width + 122] = 1;
  for (int y = 100; y < 112; ++y) g.free[y * g.width + 121] = g.free[y * g.width + 122] = 1;
  ASSERT_EQ(Components(g, {}), 1);
  const WallLayout layout = FindWallLayout(g);
  EXPECT_EQ(LayoutRooms(layout), 2);
  ASSERT_FALSE(layout.cuts.empty());
  EXPECT_EQ(Components(g, layout.cuts), 2);
}

// One 10 x 7 m room with furniture: tables, a 2 m shelf row, chairs. None
// of it forms a 5 m wall line: one layout room, no cut.
TEST(WallLayoutTest, FurnitureDoesNotSplitARoom) {
  FreeSpaceGrid g = Box(204, 144);
  Block(&g, 30, 30, 60, 45);    // table 1.5 x 0.75 m
  Block(&g, 100, 80, 130, 95);  // table
  Block(&g, 20, 110, 60, 118);  // shelf row 2 m
  Block(&g, 150, 20, 156, 26);  // chairs
  Block(&g, 160, 100, 166, 106);
  const WallLayout layout = FindWallLayout(g);
  EXPECT_EQ(LayoutRooms(layout), 1);
  EXPECT_TRUE(layout.cuts.empty());
}

// A wall with a 2.5 m opening (wider than max_gap, 1 m) and 2 m stubs: no
// line, so the two halves stay one layout room (an open plan).
TEST(WallLayoutTest, AWideOpeningWithShortStubsIsNoWall) {
  FreeSpaceGrid g = Box(244, 144);
  Block(&g, 121, 0, 122, 40);     // 2 m stub from the top wall
  Block(&g, 121, 103, 122, 143);  // 2 m stub from the bottom wall
  const WallLayout layout = FindWallLayout(g);
  EXPECT_EQ(LayoutRooms(layout), 1);
  EXPECT_TRUE(layout.cuts.empty());
}

TEST(WallLayoutTest, EmptyGridGivesNothing) {
  const WallLayout layout = FindWallLayout(FreeSpaceGrid());
  EXPECT_TRUE(layout.cuts.empty());
  EXPECT_TRUE(layout.room.empty());
}

}  // namespace
}  // namespace seekmap::navgraph
