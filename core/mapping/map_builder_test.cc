#include "core/mapping/map_builder.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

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

// A corridor 2 m wide along x with equal offices on both sides every
// 2.5 m (a door 1 m wide into each, 3 m deep), seen by a laser that sees
// 8 m: away from the corridor's ends one office looks like the next. A box
// stands in the north office at x = 15..17.5 while the robot drives out,
// and is gone when it comes back: there the office next door matches the
// map better than the right one, so branch and bound offers a closure
// 2.5 m off.
constexpr double kOfficePeriodM = 2.5;

std::vector<slam::testing::Segment> OfficeCorridor(bool with_box) {
  std::vector<slam::testing::Segment> s;
  auto wall = [&s](double x0, double y0, double x1, double y1) {
    s.push_back({{x0, y0}, {x1, y1}});
  };
  for (int k = -4; k < 16; ++k) {
    const double x = k * kOfficePeriodM + 0.025;
    for (double side : {1.0, -1.0}) {
      const double y = side + 0.025;
      wall(x, y, x + 0.75, y);                   // corridor wall, west of the door
      wall(x + 1.75, y, x + kOfficePeriodM, y);  // east of the door
      wall(x, y, x, y + side * 3.0);             // partition
      wall(x, y + side * 3.0, x + kOfficePeriodM, y + side * 3.0);  // back wall
    }
  }
  wall(-10.0, -1.0, -10.0, 1.0);
  wall(40.0, -1.0, 40.0, 1.0);
  if (with_box) {
    const double x = 6 * kOfficePeriodM + 1.0, y = 2.4;
    wall(x, y, x + 0.6, y);
    wall(x + 0.6, y, x + 0.6, y + 0.6);
    wall(x + 0.6, y + 0.6, x, y + 0.6);
    wall(x, y + 0.6, x, y);
  }
  return s;
}

struct CorridorRun {
  std::vector<TrajectoryPose> trajectory;
  std::vector<Rigid2> truth;
  MapBuilderStats stats;
  std::vector<LoopClosureRecord> records;
};

// Out along the corridor from x = 0 to x = 20, a turn on the spot, back to
// x = 0; exact odometry, a scan every 0.1 m or 10 deg.
CorridorRun DriveTheOfficeCorridor(const MapBuilderOptions& options) {
  auto builder = MapBuilder::Create(options, nullptr);
  EXPECT_TRUE(builder.ok()) << builder.status();
  const auto out = OfficeCorridor(/*with_box=*/true);
  const auto back = OfficeCorridor(/*with_box=*/false);
  std::vector<std::pair<Rigid2, bool>> path;  // pose, on the way out
  for (double x = 0.0; x <= 20.0; x += 0.1) path.push_back({{x, 0.0, 0.0}, true});
  for (int a = 1; a <= 18; ++a) path.push_back({{20.0, 0.0, a * M_PI / 18.0}, false});
  for (double x = 20.0; x >= 0.0; x -= 0.1) path.push_back({{x, 0.0, M_PI}, false});
  CorridorRun run;
  for (size_t k = 0; k < path.size(); ++k) {
    const auto& [pose, outward] = path[k];
    sensors::LaserScan scan = slam::testing::SimulateScan(pose, outward ? out : back, 360, 0.2 * k);
    for (float& r : scan.ranges_m) {
      if (r > 8.0f) r = 81.83f;  // beyond the laser's reach: no return
    }
    scan.timestamp_text = std::to_string(k);
    EXPECT_TRUE((*builder)->AddScan(scan).ok());
    run.truth.push_back(pose);
  }
  (*builder)->Finish();
  run.trajectory = (*builder)->Trajectory();
  run.stats = (*builder)->Stats();
  run.records = (*builder)->LoopClosureRecords();
  return run;
}

MapBuilderOptions CorridorOptions() {
  MapBuilderOptions options;
  options.local.submaps.num_range_data = 20;
  options.sampling_ratio = 1.0;
  options.optimize_every_n_nodes = 20;
  return options;
}

int AcceptedFarOff(const CorridorRun& run) {
  int n = 0;
  for (const LoopClosureRecord& r : run.records) {
    const bool accepted = r.outcome == LoopClosureRecord::Outcome::kAccepted;
    if (accepted && std::hypot(r.innovation.x, r.innovation.y) > 1.5) ++n;
  }
  return n;
}

int OfferedFarOff(const CorridorRun& run) {
  int n = 0;
  for (const LoopClosureRecord& r : run.records) {
    if (std::hypot(r.innovation.x, r.innovation.y) > 1.5) ++n;
  }
  return n;
}

double MaxError(const CorridorRun& run) {
  double worst = 0.0;
  for (size_t k = 0; k < run.truth.size(); ++k) {
    const Eigen::Vector2d d = run.trajectory[k].pose.translation() - run.truth[k].translation();
    worst = std::max(worst, d.norm());
  }
  return worst;
}

TEST(MapBuilderTest, AClosureToTheOfficeNextDoorIsOfferedAndRefused) {
  MapBuilderOptions unverified = CorridorOptions();
  unverified.verification.enabled = false;
  const CorridorRun trusting = DriveTheOfficeCorridor(unverified);
  // Without verification the office next door becomes a loop closure.
  ASSERT_GT(OfferedFarOff(trusting), 0);
  EXPECT_GT(AcceptedFarOff(trusting), 0);

  const CorridorRun verified = DriveTheOfficeCorridor(CorridorOptions());
  EXPECT_GT(OfferedFarOff(verified), 0);
  EXPECT_EQ(AcceptedFarOff(verified), 0);
  EXPECT_GT(verified.stats.loop_closures_rejected_drift, 0);
  EXPECT_GT(verified.stats.loop_closures, 20);  // the right closures stay
  EXPECT_LT(MaxError(verified), 0.1);
  EXPECT_GT(MaxError(trusting), MaxError(verified));
}

// Scans along `path` through the office corridor (no box), as
// DriveTheOfficeCorridor takes them.
void Drive(MapBuilder* builder, const std::vector<Rigid2>& path, int first_index) {
  const auto world = OfficeCorridor(/*with_box=*/false);
  for (size_t k = 0; k < path.size(); ++k) {
    const int index = first_index + static_cast<int>(k);
    sensors::LaserScan scan = slam::testing::SimulateScan(path[k], world, 360, 0.2 * index);
    for (float& r : scan.ranges_m) {
      if (r > 8.0f) r = 81.83f;
    }
    scan.timestamp_text = std::to_string(index);
    ASSERT_TRUE(builder->AddScan(scan).ok());
  }
}

TEST(MapBuilderTest, AStoredMapGrowsIntoNewSpaceWithoutMoving) {
  // A stored map of the corridor's first 10 m.
  std::vector<Rigid2> first;
  for (double x = 0.0; x <= 10.0; x += 0.1) first.push_back({x, 0.0, 0.0});
  auto mapped = MapBuilder::Create(CorridorOptions(), nullptr);
  ASSERT_TRUE(mapped.ok());
  Drive(mapped->get(), first, 0);
  (*mapped)->Finish();
  const FrozenMap stored = (*mapped)->Freeze();
  ASSERT_GT(stored.nodes.size(), 30u);

  auto grown = MapBuilder::CreateExtending(CorridorOptions(), nullptr, stored);
  ASSERT_TRUE(grown.ok()) << grown.status();
  MapBuilder& b = **grown;
  const int stored_submaps = b.Stats().submaps;
  EXPECT_EQ(b.Stats().nodes, static_cast<int>(stored.nodes.size()));
  EXPECT_EQ(b.Stats().loop_closure_searches, 0);  // the stored map is not re-matched
  EXPECT_EQ(b.Lines().size(), stored.lines.size());

  // Localised at x = 8 (the old map's frame is the world's here), the
  // robot drives on to x = 20, where the map knew nothing, turns and comes
  // back to x = 4 through the stored part.
  std::vector<Rigid2> second;
  for (double x = 8.0; x <= 20.0; x += 0.1) second.push_back({x, 0.0, 0.0});
  for (int a = 1; a <= 18; ++a) second.push_back({20.0, 0.0, a * M_PI / 18.0});
  for (double x = 20.0; x >= 4.0; x -= 0.1) second.push_back({x, 0.0, M_PI});
  b.StartAt(second.front());
  Drive(&b, second, 1000);
  b.Finish();

  const FrozenMap after = b.Freeze();
  ASSERT_GT(after.nodes.size(), stored.nodes.size() + 30);
  // The stored nodes stay where the map had them.
  for (size_t n = 0; n < stored.nodes.size(); ++n) {
    // (to rounding: the map pose is correction * local pose)
    EXPECT_NEAR(after.nodes[n].pose.x, stored.nodes[n].pose.x, 1e-9) << n;
    EXPECT_NEAR(after.nodes[n].pose.y, stored.nodes[n].pose.y, 1e-9) << n;
    EXPECT_NEAR(after.nodes[n].pose.theta, stored.nodes[n].pose.theta, 1e-9) << n;
  }
  // The new part is right, and tied to the old one by loop closures.
  const std::vector<TrajectoryPose> trajectory = b.Trajectory();
  ASSERT_EQ(trajectory.size(), stored.nodes.size() + second.size());
  double worst = 0.0;
  for (size_t k = 0; k < second.size(); ++k) {
    const Rigid2& pose = trajectory[stored.nodes.size() + k].pose;
    worst = std::max(worst, std::hypot(pose.x - second[k].x, pose.y - second[k].y));
  }
  EXPECT_LT(worst, 0.1);
  int to_stored = 0;
  for (const LoopClosureRecord& r : b.LoopClosureRecords()) {
    if (r.outcome == LoopClosureRecord::Outcome::kAccepted && r.submap < stored_submaps &&
        r.node >= static_cast<int>(stored.nodes.size())) {
      ++to_stored;
    }
  }
  EXPECT_GT(to_stored, 5);
  // The grown map spans the corridor to x = 20 and beyond (the laser sees 8 m).
  const OccupancyGrid grid = b.RenderOccupancyGrid(0.05);
  EXPECT_GT(grid.width * 0.05, 25.0);
  EXPECT_LT(stored.nodes.back().pose.x, 10.1);
}

}  // namespace
}  // namespace seekmap::mapping
