#include "core/mapping/map_server.h"

#include <filesystem>
#include <string>

#include "gtest/gtest.h"

namespace seekmap::mapping {
namespace {

OccupancyGrid MakeGrid() {
  OccupancyGrid grid;
  grid.resolution_m = 0.05;
  grid.origin = Eigen::Vector2d(-1.25, 3.5);
  grid.width = 4;
  grid.height = 3;
  // Row 0 = bottom: unknown, free, occupied, borderline.
  grid.cells = {-1, 0,  100, 50,  //
                10, 19, 66,  90,  //
                0,  0,  -1,  100};
  return grid;
}

TEST(MapServerTest, EncodesTrinaryWithRowZeroAtTheTop) {
  const MapServerFiles files = EncodeMapServer(MakeGrid(), "map.pgm");
  const std::string header = "P5\n";
  ASSERT_EQ(files.pgm.compare(0, header.size(), header), 0);
  const size_t pixels = files.pgm.size() - 12;
  // Last 12 bytes are the pixels; first image row is the grid's top row (j = 2).
  const auto px = [&](int row, int col) {
    return static_cast<unsigned char>(files.pgm[pixels + static_cast<size_t>(row) * 4 + col]);
  };
  EXPECT_EQ(px(0, 0), 254);  // j = 2: 0 -> free
  EXPECT_EQ(px(0, 2), 205);  // unknown
  EXPECT_EQ(px(0, 3), 0);    // occupied
  EXPECT_EQ(px(2, 0), 205);  // j = 0: unknown
  EXPECT_EQ(px(2, 1), 254);
  EXPECT_EQ(px(2, 2), 0);
  EXPECT_EQ(px(2, 3), 205);  // 50 % is neither free nor occupied
  EXPECT_EQ(px(1, 0), 254);  // 10 % < 19.6 %
  EXPECT_EQ(px(1, 1), 254);  // 19 % < 19.6 %
  EXPECT_EQ(px(1, 2), 0);    // 66 % > 65 %
  EXPECT_NE(files.yaml.find("image: map.pgm\n"), std::string::npos);
  EXPECT_NE(files.yaml.find("origin: [-1.250000, 3.500000, 0.0]"), std::string::npos);
  EXPECT_NE(files.yaml.find("negate: 0\n"), std::string::npos);
  EXPECT_NE(files.yaml.find("occupied_thresh: 0.650\n"), std::string::npos);
  EXPECT_NE(files.yaml.find("free_thresh: 0.196\n"), std::string::npos);
}

TEST(MapServerTest, RoundTripThroughFilesGivesTheTrinaryGrid) {
  const OccupancyGrid grid = MakeGrid();
  const std::string dir = ::testing::TempDir() + "/map_server_test";
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(WriteMapServer(grid, dir + "/office").ok());
  const absl::StatusOr<OccupancyGrid> back = ReadMapServer(dir + "/office.yaml");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_DOUBLE_EQ(back->resolution_m, grid.resolution_m);
  EXPECT_NEAR(back->origin.x(), grid.origin.x(), 1e-9);
  EXPECT_NEAR(back->origin.y(), grid.origin.y(), 1e-9);
  ASSERT_EQ(back->width, grid.width);
  ASSERT_EQ(back->height, grid.height);
  const std::vector<int8_t> trinary = {-1, 0, 100, -1,   //
                                       0,  0, 100, 100,  //
                                       0,  0, -1,  100};
  EXPECT_EQ(back->cells, trinary);
  // A second trip is exact.
  ASSERT_TRUE(WriteMapServer(*back, dir + "/office2").ok());
  const absl::StatusOr<OccupancyGrid> again = ReadMapServer(dir + "/office2.yaml");
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->cells, back->cells);
}

TEST(MapServerTest, MalformedInputNamesTheProblem) {
  const MapServerFiles files = EncodeMapServer(MakeGrid(), "map.pgm");
  auto truncated = DecodeMapServer(files.pgm.substr(0, files.pgm.size() - 1), files.yaml);
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.status().message().find("truncated"), std::string::npos);
  auto no_resolution = DecodeMapServer(files.pgm, "image: map.pgm\norigin: [0, 0, 0]\n");
  ASSERT_FALSE(no_resolution.ok());
  EXPECT_NE(no_resolution.status().message().find("resolution"), std::string::npos);
  auto bad_magic = DecodeMapServer("P2\n1 1\n255\n0", files.yaml);
  EXPECT_FALSE(bad_magic.ok());
}

}  // namespace
}  // namespace seekmap::mapping
