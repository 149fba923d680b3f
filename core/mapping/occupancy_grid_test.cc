#include "core/mapping/occupancy_grid.h"

#include "core/slam/testing/synthetic_room.h"
#include "gtest/gtest.h"

namespace seekmap::mapping {
namespace {

TEST(OccupancyGridTest, RendersWallsOccupiedAndTheInsideFree) {
  const auto segments = slam::testing::RoomSegments();
  std::vector<slam::RangeData> data;
  std::vector<Rigid2> poses = {{0.0, 0.0, 0.0}, {-2.5, 0.5, 0.3}, {2.5, -1.0, -0.5}};
  for (const Rigid2& pose : poses) {
    data.push_back(
        slam::ToRangeData(slam::testing::SimulateScan(pose, segments), slam::RangeDataOptions{}));
  }
  std::vector<std::pair<const slam::RangeData*, Rigid2>> input;
  for (size_t i = 0; i < data.size(); ++i) input.emplace_back(&data[i], poses[i]);
  const OccupancyGrid grid = RenderOccupancyGrid(input, 0.05, slam::RangeDataInserterOptions{});
  ASSERT_GT(grid.width, 0);
  // Cropped to the room (8 m x 5 m) plus at most a cell or two.
  EXPECT_NEAR(grid.width * 0.05, 8.05, 0.16);
  EXPECT_NEAR(grid.height * 0.05, 5.05, 0.16);
  auto cell_at = [&](double x, double y) {
    const int i = static_cast<int>(std::floor((x - grid.origin.x()) / grid.resolution_m));
    const int j = static_cast<int>(std::floor((y - grid.origin.y()) / grid.resolution_m));
    return grid.at(i, j);
  };
  EXPECT_GT(cell_at(4.025, 0.0), 50);   // east wall (walls sit on cell centres)
  EXPECT_GT(cell_at(0.0, -2.475), 50);  // south wall
  const int8_t inside = cell_at(0.6, 0.3);
  EXPECT_GE(inside, 0);
  EXPECT_LT(inside, 50);
}

TEST(OccupancyGridTest, EmptyInputGivesEmptyGrid) {
  const OccupancyGrid grid = RenderOccupancyGrid({}, 0.1, slam::RangeDataInserterOptions{});
  EXPECT_EQ(grid.width, 0);
  EXPECT_EQ(grid.height, 0);
  EXPECT_TRUE(grid.cells.empty());
}

}  // namespace
}  // namespace seekmap::mapping
