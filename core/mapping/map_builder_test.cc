#include "core/mapping/map_builder.h"

#include <cmath>

#include "core/slam/testing/synthetic_room.h"
#include "gtest/gtest.h"

namespace seekmap::mapping {
namespace {

// Drives around the synthetic room (two laps of an ellipse) with exact
// odometry; small submaps so that some finish and get searched.
std::vector<TrajectoryPose> RunRoom(const MapBuilderOptions& options, MapBuilder** keep,
                                    std::unique_ptr<MapBuilder>* owner) {
  auto builder = MapBuilder::Create(options, nullptr);
  EXPECT_TRUE(builder.ok()) << builder.status();
  const auto segments = slam::testing::RoomSegments();
  for (int k = 0; k < 160; ++k) {
    const double a = 2.0 * M_PI * k / 80.0;
    const Rigid2 pose{2.2 * std::cos(a), 1.2 * std::sin(a), a + M_PI / 2};
    sensors::LaserScan scan = slam::testing::SimulateScan(pose, segments, 360, 0.5 * k);
    scan.timestamp_text = std::to_string(k);
    EXPECT_TRUE((*builder)->AddScan(scan).ok());
  }
  (*builder)->Finish();
  *owner = std::move(*builder);
  *keep = owner->get();
  return (*keep)->Trajectory();
}

MapBuilderOptions SmallSubmaps() {
  MapBuilderOptions options;
  options.local.submaps.num_range_data = 10;
  options.sampling_ratio = 1.0;
  options.optimize_every_n_nodes = 20;
  return options;
}

TEST(MapBuilderTest, RendersTheRoomAndItsWallLines) {
  MapBuilder* builder = nullptr;
  std::unique_ptr<MapBuilder> owner;
  const auto trajectory = RunRoom(SmallSubmaps(), &builder, &owner);
  ASSERT_EQ(trajectory.size(), 160u);
  const MapBuilderStats stats = builder->Stats();
  EXPECT_GT(stats.finished_submaps, 2);
  EXPECT_GT(stats.loop_closures, 0);

  // The map frame is the first scan's pose: world = first * map; it is
  // turned by 90 deg, so the 8 m x 5 m room is 5 m wide and 8 m tall.
  const Rigid2 first{2.2, 0.0, M_PI / 2};
  const OccupancyGrid grid = builder->RenderOccupancyGrid(0.05);
  ASSERT_GT(grid.width, 0);
  EXPECT_NEAR(grid.width * 0.05, 5.05, 0.3);
  EXPECT_NEAR(grid.height * 0.05, 8.05, 0.3);
  auto cell_at = [&](double x, double y) {
    const Eigen::Vector2d m = first.Inverse() * Eigen::Vector2d(x, y);
    return grid.at(static_cast<int>(std::floor((m.x() - grid.origin.x()) / 0.05)),
                   static_cast<int>(std::floor((m.y() - grid.origin.y()) / 0.05)));
  };
  EXPECT_GT(cell_at(4.025, 0.3), 50);  // east wall
  EXPECT_GE(cell_at(0.0, 0.0), 0);
  EXPECT_LT(cell_at(0.0, 0.0), 50);

  const std::vector<slam::LineSegment> lines = builder->Lines();
  ASSERT_FALSE(lines.empty());
  int on_outer_wall = 0;
  for (const auto& line : lines) {
    const Eigen::Vector2d m = first * Eigen::Vector2d(0.5 * (line.start + line.end));
    if (std::abs(std::abs(m.x() - 0.025) - 4.0) < 0.05 ||
        std::abs(std::abs(m.y() - 0.025) - 2.5) < 0.05) {
      ++on_outer_wall;
    }
  }
  EXPECT_GT(on_outer_wall, static_cast<int>(lines.size()) / 3);
}

TEST(MapBuilderTest, TinyMatcherCacheGivesTheSameTrajectory) {
  MapBuilder* a = nullptr;
  MapBuilder* b = nullptr;
  std::unique_ptr<MapBuilder> owner_a, owner_b;
  MapBuilderOptions tiny = SmallSubmaps();
  tiny.max_matcher_cache_bytes = 1;  // every search rebuilds its grids
  const auto with_cache = RunRoom(SmallSubmaps(), &a, &owner_a);
  const auto without = RunRoom(tiny, &b, &owner_b);
  ASSERT_EQ(with_cache.size(), without.size());
  for (size_t i = 0; i < with_cache.size(); ++i) {
    EXPECT_DOUBLE_EQ(with_cache[i].pose.x, without[i].pose.x);
    EXPECT_DOUBLE_EQ(with_cache[i].pose.theta, without[i].pose.theta);
  }
  EXPECT_GT(b->Stats().matcher_builds, a->Stats().matcher_builds);
}

}  // namespace
}  // namespace seekmap::mapping
