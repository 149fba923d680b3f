#include "drivers/sim/world.h"

#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::drivers::sim {
namespace {

using ::testing::HasSubstr;

// 10 x 10 cells of 0.1 m; column cx = 7 occupied.
World WallWorld() {
  std::vector<uint8_t> occupied(100, 0);
  for (int cy = 0; cy < 10; ++cy) occupied[cy * 10 + 7] = 1;
  return World("wall", 10, 10, 0.1, std::move(occupied));
}

// A unique directory under ::testing::TempDir(), removed with its contents.
class ScratchDir {
 public:
  ScratchDir() {
    std::string base = ::testing::TempDir();
    if (base.empty() || base.back() != '/') base += '/';
    std::string pattern = base + "sim_world_test_XXXXXX";
    EXPECT_NE(::mkdtemp(pattern.data()), nullptr);
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  std::string Path(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

TEST(WorldTest, CastRayExactDistances) {
  const World world = WallWorld();
  // Wall's left edge at x = 0.7.
  EXPECT_NEAR(world.CastRay(0.25, 0.55, 0.0, 8.0), 0.45, 1e-12);
  // Backwards to the grid border (outside is occupied).
  EXPECT_NEAR(world.CastRay(0.25, 0.55, std::numbers::pi, 8.0), 0.25, 1e-12);
  EXPECT_NEAR(world.CastRay(0.25, 0.55, 0.5 * std::numbers::pi, 8.0), 0.45, 1e-12);
  // 60 degrees up and right: the wall at x = 0.7 is reached after
  // 0.45 / cos(60) = 0.9 m, but y = 1.0 (the border) after 0.45 / sin(60).
  EXPECT_NEAR(world.CastRay(0.25, 0.55, std::numbers::pi / 3.0, 8.0),
              0.45 / std::sin(std::numbers::pi / 3.0), 1e-12);
  // 30 degrees: the wall first (0.45 / cos 30 = 0.5196 m, y = 0.81).
  EXPECT_NEAR(world.CastRay(0.25, 0.55, std::numbers::pi / 6.0, 8.0),
              0.45 / std::cos(std::numbers::pi / 6.0), 1e-12);
}

TEST(WorldTest, CastRayMaxRangeAndOccupiedStart) {
  const World world = WallWorld();
  EXPECT_DOUBLE_EQ(world.CastRay(0.25, 0.55, 0.0, 0.3), 0.3);
  EXPECT_DOUBLE_EQ(world.CastRay(0.25, 0.55, 0.0, 0.45), 0.45);
  EXPECT_DOUBLE_EQ(world.CastRay(0.75, 0.55, 0.0, 8.0), 0.0);  // inside the wall
  EXPECT_DOUBLE_EQ(world.CastRay(-1.0, 0.55, 0.0, 8.0), 0.0);  // outside the grid
}

TEST(WorldTest, CastRayDiagonalThroughCorners) {
  std::vector<uint8_t> occupied(100, 0);
  occupied[3 * 10 + 3] = 1;
  const World world("dot", 10, 10, 0.1, std::move(occupied));
  EXPECT_NEAR(world.CastRay(0.05, 0.05, std::numbers::pi / 4.0, 8.0), 0.25 * std::numbers::sqrt2,
              1e-9);
}

TEST(WorldTest, TraceRayVisitsCellsBeforeTheHit) {
  const World world = WallWorld();
  std::vector<int> xs;
  world.TraceRay(0.25, 0.55, 0.0, 8.0, [&](int cx, int cy) {
    EXPECT_EQ(cy, 5);
    xs.push_back(cx);
  });
  EXPECT_EQ(xs, (std::vector<int>{2, 3, 4, 5, 6}));
}

TEST(WorldTest, Clearance) {
  const World world = WallWorld();
  EXPECT_NEAR(world.ClearanceM(6, 5), 0.05, 1e-6);
  EXPECT_NEAR(world.ClearanceM(4, 5), 0.25, 1e-6);
  EXPECT_NEAR(world.ClearanceM(0, 5), 0.05, 1e-6);  // the border is occupied
  EXPECT_EQ(world.ClearanceM(7, 5), 0.0);
  EXPECT_EQ(world.ClearanceM(-1, 5), 0.0);
}

TEST(WorldTest, FromImageMapsPixelsToTheWorldFrame) {
  ScratchDir dir;
  // Row 0 is the top of the map (cy = 2).
  cv::Mat image(3, 4, CV_8U, cv::Scalar(255));
  image.at<uint8_t>(0, 1) = 0;
  image.at<uint8_t>(0, 2) = 250;  // free (>= 250)
  image.at<uint8_t>(0, 3) = 249;  // occupied
  image.at<uint8_t>(2, 0) = 100;  // bottom-left pixel
  const std::string path = dir.Path("tiny_plan.png");
  ASSERT_TRUE(cv::imwrite(path, image));
  absl::StatusOr<World> world = World::FromImage(path, 0.05);
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ(world->name(), "tiny_plan");
  EXPECT_EQ(world->width_cells(), 4);
  EXPECT_EQ(world->height_cells(), 3);
  EXPECT_DOUBLE_EQ(world->resolution_m(), 0.05);
  EXPECT_FALSE(world->IsOccupied(0, 2));
  EXPECT_TRUE(world->IsOccupied(1, 2));
  EXPECT_FALSE(world->IsOccupied(2, 2));
  EXPECT_TRUE(world->IsOccupied(3, 2));
  EXPECT_TRUE(world->IsOccupied(0, 0));
  EXPECT_TRUE(world->IsOccupiedAt(0.01, 0.01));
  EXPECT_FALSE(world->IsOccupiedAt(0.06, 0.01));
}

TEST(WorldTest, FromImageErrorsNameTheFile) {
  ScratchDir dir;
  const std::string missing = dir.Path("missing.png");
  absl::StatusOr<World> world = World::FromImage(missing, 0.05);
  EXPECT_EQ(world.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(world.status().message()), HasSubstr(missing));

  const std::string garbage = dir.Path("garbage.png");
  std::ofstream(garbage) << "this is not a PNG";
  world = World::FromImage(garbage, 0.05);
  EXPECT_EQ(world.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(world.status().message()), HasSubstr(garbage));

  world = World::FromImage(garbage, 0.0);
  EXPECT_EQ(world.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(world.status().message()), HasSubstr("resolution_m"));
}

TEST(WorldTest, BuiltInFlat) {
  const World flat = World::BuiltInFlat();
  EXPECT_EQ(flat.width_cells(), 200);
  EXPECT_EQ(flat.height_cells(), 160);
  EXPECT_DOUBLE_EQ(flat.width_m(), 10.0);
  EXPECT_DOUBLE_EQ(flat.height_m(), 8.0);
  // Closed by walls.
  EXPECT_TRUE(flat.IsOccupiedAt(0.05, 4.0));
  EXPECT_TRUE(flat.IsOccupiedAt(5.0, 7.95));
  const std::vector<Place> places = World::BuiltInFlatPlaces();
  ASSERT_EQ(places.size(), 6u);
  for (const Place& p : places) {
    EXPECT_GE(flat.ClearanceAtM(p.x_m, p.y_m), 0.4) << p.name;
  }
  // Doorways: the centre of the bathroom door (0.8 m) keeps ~0.375 m free
  // either side; the wall next to it is solid.
  EXPECT_GT(flat.ClearanceAtM(5.2, 3.35), 0.33);
  EXPECT_TRUE(flat.IsOccupiedAt(4.5, 3.35));
}

}  // namespace
}  // namespace seekmap::drivers::sim
