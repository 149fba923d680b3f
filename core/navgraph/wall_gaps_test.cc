#include "core/navgraph/wall_gaps.h"

#include <vector>

#include "core/navgraph/grid_test_util.h"
#include "gtest/gtest.h"

namespace seekmap::navgraph {
namespace {

using testing::Block;
using testing::Components;

// 8 x 4 m at 0.05 m, outer walls two cells thick.
FreeSpaceGrid EmptyGrid() { return testing::WalledGrid(160, 80); }

TEST(WallGapsTest, BrokenWallIsClosed) {
  FreeSpaceGrid g = EmptyGrid();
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
  FreeSpaceGrid g = EmptyGrid();
  Block(&g, 2, 40, 60, 41);
  Block(&g, 110, 40, 157, 41);  // 2.5 m gap between the two pieces
  WallGapOptions o;
  o.max_gap_m = 2.0;
  EXPECT_EQ(Components(g, FindWallGaps(g, o)), 1);
  o.max_gap_m = 2.6;
  EXPECT_EQ(Components(g, FindWallGaps(g, o)), 2);
}

TEST(WallGapsTest, SparseClutterAndThickBlocksAreNoWalls) {
  FreeSpaceGrid g = EmptyGrid();
  // Chair legs along a row: 2 cells every 20 (10 % fill).
  for (int x = 4; x < 156; x += 20) Block(&g, x, 30, x + 1, 31);
  // A row of thick cabinets (1 m deep) with 0.3 m gaps.
  for (int x = 4; x < 150; x += 26) Block(&g, x, 50, x + 19, 69);
  EXPECT_TRUE(FindWallGaps(g).empty());
}

TEST(WallGapsTest, OuterBoundaryGivesNoCuts) {
  // The map's ragged edge: obstacles with free space on one side only.
  FreeSpaceGrid g = EmptyGrid();
  for (int x = 2; x < 158; x += 7) Block(&g, x, 2, x + 2, 4);
  EXPECT_TRUE(FindWallGaps(g).empty());
}

}  // namespace
}  // namespace seekmap::navgraph
