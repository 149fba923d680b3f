#include "drivers/sim/explorer.h"

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/sim/laser_sim.h"
#include "drivers/sim/sim_robot.h"
#include "drivers/sim/world.h"
#include "gtest/gtest.h"

namespace seekmap::drivers::sim {
namespace {

using sensors::Pose2;

struct TourResult {
  bool finished = false;
  double sim_time_s = 0.0;
  double distance_m = 0.0;
  double coverage = 0.0;
  uint64_t collisions = 0;
  double wall_s = 0.0;
  std::unique_ptr<Explorer> explorer;
};

// Runs robot + laser + explorer directly (no message queue), 10 ms steps,
// 5 Hz scans, until the explorer finishes or max_s passes.
TourResult Tour(const World& world, uint64_t seed, double max_s) {
  const auto wall_start = std::chrono::steady_clock::now();
  const SimRobotOptions robot_options;
  ExplorerOptions explorer_options;
  explorer_options.robot_radius_m = robot_options.radius_m;
  const std::optional<Pose2> start =
      Explorer::DefaultStartPose(world, robot_options.radius_m + explorer_options.safety_margin_m);
  EXPECT_TRUE(start.has_value());
  SimRobot robot(&world, robot_options, *start, seed);
  LaserSim laser(&world, LaserSimOptions(), seed + 1);
  auto owned = std::make_unique<Explorer>(&world, explorer_options, *start);
  Explorer& explorer = *owned;
  constexpr double kDt = 0.01;
  sensors::LaserScan scan;
  int64_t step = 0;
  for (; step * kDt < max_s && !explorer.finished(); ++step) {
    if (step % 20 == 0) {
      const Pose2 laser_pose = Compose(robot.true_pose(), laser.mount());
      laser.Scan(laser_pose, &scan);
      explorer.Observe(laser_pose, scan);
    }
    const Explorer::Command c = explorer.Update(robot.true_pose(), step * kDt, robot.collided());
    robot.SetCommand(c.v_mps, c.omega_radps);
    robot.Step(kDt);
  }
  TourResult r;
  r.finished = explorer.finished();
  r.sim_time_s = step * kDt;
  r.distance_m = robot.distance_travelled_m();
  r.coverage = explorer.coverage();
  r.collisions = robot.collisions();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  std::cout << "[tour] " << world.name() << ": finished " << r.finished << " in " << r.sim_time_s
            << " simulated s (" << r.sim_time_s / 60.0 << " min), " << r.distance_m
            << " m driven, coverage " << 100.0 * r.coverage << " % of "
            << explorer.target_cells() * world.resolution_m() * world.resolution_m()
            << " m^2 target (connected free "
            << explorer.connected_free_cells() * world.resolution_m() * world.resolution_m()
            << " m^2), viewpoints " << explorer.viewpoints_planned() << " planned / "
            << explorer.viewpoints_visited() << " visited / " << explorer.viewpoints_skipped()
            << " skipped / " << explorer.goals_dropped() << " dropped, " << r.collisions
            << " collision steps, wall " << r.wall_s << " s\n";
  r.explorer = std::move(owned);
  return r;
}

TEST(ExplorerTest, BuiltInFlatDoorwaysArePassable) {
  const World flat = World::BuiltInFlat();
  const ExplorerOptions options;
  const double clearance = options.robot_radius_m + options.safety_margin_m;
  const std::vector<Place> places = World::BuiltInFlatPlaces();
  for (const Place& a : places) {
    for (const Place& b : places) {
      EXPECT_TRUE(Explorer::PathExists(flat, clearance, a.x_m, a.y_m, b.x_m, b.y_m))
          << a.name << " -> " << b.name;
    }
  }
  // A robot twice as wide does not fit through the doorways.
  EXPECT_FALSE(
      Explorer::PathExists(flat, 0.5, places[0].x_m, places[0].y_m, places[1].x_m, places[1].y_m));
}

TEST(ExplorerTest, DefaultStartPoseIsFreeAndDeterministic) {
  const World flat = World::BuiltInFlat();
  const std::optional<Pose2> a = Explorer::DefaultStartPose(flat, 0.32);
  const std::optional<Pose2> b = Explorer::DefaultStartPose(flat, 0.32);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->x, b->x);
  EXPECT_EQ(a->y, b->y);
  EXPECT_GE(flat.ClearanceAtM(a->x, a->y), 0.32);
  EXPECT_NEAR(a->x, 5.0, 1.0);
  EXPECT_NEAR(a->y, 4.0, 1.0);
  const World solid("solid", 4, 4, 0.05, std::vector<uint8_t>(16, 1));
  EXPECT_FALSE(Explorer::DefaultStartPose(solid, 0.1).has_value());
}

TEST(ExplorerTest, ToursTheBuiltInFlat) {
  const World flat = World::BuiltInFlat();
  const TourResult r = Tour(flat, 1, 1800.0);
  const Explorer* explorer = r.explorer.get();
  EXPECT_TRUE(r.finished);
  EXPECT_LT(r.sim_time_s, 1800.0);  // < 30 simulated minutes
  EXPECT_GT(r.coverage, 0.95);
  // The target is most of the flat's free space.
  EXPECT_GT(explorer->target_cells(), 0.9 * explorer->connected_free_cells());
}

TEST(ExplorerTest, ValidationNamesTheField) {
  ExplorerOptions options;
  options.view_range_m = 0.0;
  EXPECT_NE(std::string(options.Validate().message()).find("explorer.view_range_m"),
            std::string::npos);
  EXPECT_TRUE(ExplorerOptions().Validate().ok());
}

std::string DataRoot() {
  const char* env = std::getenv("SEEKMAP_DATA");
  return env != nullptr && env[0] != '\0' ? env : SEEKMAP_DATA_DEFAULT;
}

// The smallest IPA floor plan (by file size) without furniture.
std::string SmallestIpaMap(const std::string& dir) {
  std::string best;
  uintmax_t best_size = UINTMAX_MAX;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".png" || name.find("_furnitures") != std::string::npos ||
        name.find("_gt_") != std::string::npos) {
      continue;
    }
    const uintmax_t size = entry.file_size(error);
    if (size < best_size || (size == best_size && entry.path().string() < best)) {
      best_size = size;
      best = entry.path().string();
    }
  }
  return best;
}

TEST(ExplorerTest, ToursAnIpaMap) {
  const std::string dir = DataRoot() + "/rooms/ipa/maps";
  const std::string path = SmallestIpaMap(dir);
  if (path.empty()) GTEST_SKIP() << "SKIPPED: real data not found at " << dir;
  absl::StatusOr<World> world = World::FromImage(path, 0.05);
  ASSERT_TRUE(world.ok()) << world.status();
  const TourResult r = Tour(*world, 3, 3.0 * 3600.0);
  EXPECT_TRUE(r.finished) << path;
  EXPECT_GT(r.coverage, 0.95) << path;
}

}  // namespace
}  // namespace seekmap::drivers::sim
