#include "daemon/runtime/mapper.h"

#include <atomic>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/synchronization/notification.h"
#include "core/slam/testing/synthetic_room.h"
#include "gtest/gtest.h"

namespace seekmap::runtime {
namespace {

using std::chrono::milliseconds;

sensors::SensorMessage Scan(double x) {
  sensors::LaserScan s;
  s.has_poses = true;
  s.robot_pose = {x, 2 * x, 0.1};
  s.ranges_m = {1.0F, 2.0F};
  return s;
}

TEST(MapperTest, IntegratesMessagesAndPublishesItsStatus) {
  SensorQueue q(16);
  Mapper m(MapperOptions(), &q, {});
  std::vector<sensors::SensorMessage> batch = {Scan(1), Scan(2)};
  sensors::OdometryReading odom;
  odom.pose = {5, 6, 0.5};
  batch.emplace_back(odom);
  q.PushAll(&batch);
  m.Cycle();
  const auto status = m.status();
  EXPECT_EQ(status->laser_scans, 2u);
  EXPECT_EQ(status->odometry_readings, 3u);
  EXPECT_DOUBLE_EQ(status->pose.x, 5.0);
  EXPECT_EQ(status->mode, MappingMode::kOdometry);
  // The trajectory is in the status: no command needed to read it.
  ASSERT_EQ(status->trajectory.size(), 2u);
  EXPECT_DOUBLE_EQ(status->trajectory[1].x, 2.0);
}

// The synthetic room's scans from poses along a line, as a robot mapping it.
std::vector<sensors::SensorMessage> RoomScans(int n) {
  const auto segments = slam::testing::RoomSegments();
  std::vector<sensors::SensorMessage> out;
  for (int k = 0; k < n; ++k) {
    const Rigid2 pose{-1.0 + 0.05 * k, -0.5, 0.2};
    sensors::LaserScan scan = slam::testing::SimulateScan(pose, segments, 360, 0.2 * k);
    scan.has_poses = true;
    scan.robot_pose = {pose.x, pose.y, pose.theta};
    scan.laser_pose = scan.robot_pose;
    out.push_back(std::move(scan));
  }
  return out;
}

TEST(MapperTest, TheStatusCarriesAViewOfTheSlamMap) {
  SensorQueue q(64);
  const MapperOptions options;
  auto builder = mapping::MapBuilder::Create(options.mapping, nullptr);
  ASSERT_TRUE(builder.ok());
  Mapper m(options, &q, {MappingState{}, std::move(*builder)});
  std::vector<sensors::SensorMessage> batch = RoomScans(20);
  q.PushAll(&batch);
  // A cycle keeps to its time budget: cycle until all are integrated.
  for (int i = 0; i < 100 && m.status()->laser_scans < 20; ++i) m.Cycle();
  const auto status = m.status();
  EXPECT_EQ(status->mode, MappingMode::kMapping);
  ASSERT_TRUE(status->slam.has_value());
  // Read on this thread while the loop could go on: the view is immutable.
  EXPECT_EQ(status->slam->Trajectory().size(), 20u);
  EXPECT_GE(status->slam->num_nodes(), 1u);
  EXPECT_FALSE(status->slam->Freeze().nodes.empty());
}

TEST(MapperTest, CommandsRunOnTheOwnerAndSeeTheState) {
  SensorQueue q(16);
  Mapper m(MapperOptions(), &q, {});
  std::vector<sensors::SensorMessage> batch = {Scan(3)};
  q.PushAll(&batch);
  auto f = m.commands().Post<uint64_t>(
      [](Mapper& owner) -> absl::StatusOr<uint64_t> { return owner.state().laser_scans; });
  m.Cycle();
  auto r = Await(f, milliseconds(100), "mapping");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, 1u);
}

TEST(MapperTest, ABuildOfAReplacedMapIsNotPublished) {
  SensorQueue q(16);
  std::vector<std::function<void()>> tasks;
  Mapper m(MapperOptions(), &q, {},
           [&](std::function<void()> task) { tasks.push_back(std::move(task)); });
  std::vector<sensors::SensorMessage> batch = {Scan(1)};
  q.PushAll(&batch);
  m.Cycle();  // schedules a products build of this map
  ASSERT_EQ(tasks.size(), 1u);
  const uint64_t old_generation = m.products()->generation;
  MapSession replaced = m.Swap({});  // NewMap
  EXPECT_NE(m.products()->generation, old_generation);
  EXPECT_EQ(replaced.state.laser_scans, 1u);
  const uint64_t version = m.products()->version;
  tasks[0]();  // the old map's build finishes late
  EXPECT_EQ(m.products()->version, version) << "the old map's rooms came back";

  // A swap in a command (LoadMap) is served at once, and a build of the
  // state it replaced that finishes late is dropped too.
  tasks.clear();
  m.Cycle();  // a build of the new map
  ASSERT_EQ(tasks.size(), 1u);
  auto swap = m.commands().Post<MapSession>([](Mapper& owner) -> absl::StatusOr<MapSession> {
    MapSession next;
    next.state.laser_scans = 7;
    return owner.Swap(std::move(next));
  });
  m.Cycle();
  auto old = Await(swap, milliseconds(100), "mapping");
  ASSERT_TRUE(old.ok());
  EXPECT_EQ(m.status()->laser_scans, 7u);
  const uint64_t loaded = m.products()->generation;
  EXPECT_NE(loaded, old->state.generation);
  const uint64_t loaded_version = m.products()->version;
  tasks[0]();
  EXPECT_EQ(m.products()->version, loaded_version);
  // Swapping the old session back (LoadMap's undo) makes it live again.
  auto undo = m.commands().Post<bool>([&old](Mapper& owner) -> absl::StatusOr<bool> {
    owner.Swap(std::move(*old));
    return true;
  });
  m.Cycle();
  ASSERT_TRUE(AwaitCompletion(undo).ok());
  EXPECT_EQ(m.status()->laser_scans, 0u) << "the session before the load";
  EXPECT_NE(m.products()->generation, loaded);
}

TEST(MapperTest, ClosedQueueFailsPendingAndNewCommands) {
  SensorQueue q(16);
  Mapper m(MapperOptions(), &q, {});
  auto pending = m.commands().Post<bool>([](Mapper&) -> absl::StatusOr<bool> { return true; });
  m.commands().Close();
  EXPECT_EQ(AwaitCompletion(pending).status().code(), absl::StatusCode::kUnavailable);
  auto late = m.commands().Post<bool>([](Mapper&) -> absl::StatusOr<bool> { return true; });
  EXPECT_EQ(Await(late, milliseconds(10), "mapping").status().code(),
            absl::StatusCode::kUnavailable);
}

TEST(MapperTest, ACommandThatTimedOutNeverRunsLate) {
  SensorQueue q(16);
  Mapper m(MapperOptions(), &q, {});
  auto ran = std::make_shared<std::atomic<int>>(0);
  auto f = m.commands().Post<bool>([ran](Mapper& owner) -> absl::StatusOr<bool> {
    ++*ran;
    owner.state().laser_scans = 99;
    return true;
  });
  // The loop is stalled: nobody answers.
  auto r = Await(f, milliseconds(5), "mapping");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(r.status().message().find("dropped"), std::string_view::npos) << r.status();
  // The loop resumes: the abandoned command is skipped.
  m.Cycle();
  m.Cycle();
  EXPECT_EQ(ran->load(), 0);
  EXPECT_EQ(m.status()->laser_scans, 0u);
}

TEST(MapperTest, ACommandRunningAtTheTimeoutIsWaitedFor) {
  SensorQueue q(16);
  Mapper m(MapperOptions(), &q, {});
  absl::Notification started, release;
  auto f = m.commands().Post<int>([&](Mapper&) -> absl::StatusOr<int> {
    started.Notify();
    release.WaitForNotification();
    return 42;
  });
  std::thread loop([&] { m.Cycle(); });
  started.WaitForNotification();
  std::thread releaser([&] {
    std::this_thread::sleep_for(milliseconds(50));
    release.Notify();
  });
  // Times out while the command runs: waits for it instead of dropping it.
  auto r = Await(f, milliseconds(5), "mapping");
  loop.join();
  releaser.join();
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(*r, 42);
}

// The synthetic room mapped from exact poses on an ellipse.
std::shared_ptr<const mapping::FrozenMap> RoomMap() {
  auto map = std::make_shared<mapping::FrozenMap>();
  const auto segments = slam::testing::RoomSegments();
  for (int k = 0; k < 40; ++k) {
    const double a = 2.0 * M_PI * k / 40.0;
    mapping::FrozenMapNode& node = map->nodes.emplace_back();
    node.timestamp_s = 0.5 * k;
    node.pose = Rigid2{2.2 * std::cos(a), 1.2 * std::sin(a), a + M_PI / 2};
    node.range_data = slam::ToRangeData(slam::testing::SimulateScan(node.pose, segments),
                                        slam::RangeDataOptions{});
  }
  return map;
}

TEST(MapperTest, LocalisesInARestoredSlamMap) {
  SensorQueue q(64);
  MappingState restored;
  restored.slam_map = RoomMap();
  // Relocalisation inline (no worker): the state is restored, the robot's
  // start unknown. Localising only: the map never changes.
  MapperOptions options;
  options.extend_loaded_maps = false;
  Mapper m(options, &q, {});
  auto session = m.SessionFor(std::move(restored));
  ASSERT_TRUE(session.ok()) << session.status();
  EXPECT_EQ(session->builder, nullptr);
  ASSERT_NE(session->state.localizer, nullptr);
  m.Swap(*std::move(session));
  EXPECT_EQ(m.status()->mode, MappingMode::kLocalizing);
  const auto segments = slam::testing::RoomSegments();
  const Rigid2 odometry_frame{5.0, 5.0, 1.0};
  int localized_at = -1;
  for (int k = 0; k < 30; ++k) {
    const Rigid2 truth{-1.0 + 0.05 * k, -0.5, 0.2};
    sensors::LaserScan scan = slam::testing::SimulateScan(truth, segments, 360, 0.1 * k);
    const Rigid2 odometry = odometry_frame * truth;
    scan.robot_pose = {odometry.x, odometry.y, odometry.theta};
    scan.laser_pose = scan.robot_pose;
    std::vector<sensors::SensorMessage> batch = {scan};
    q.PushAll(&batch);
    m.Cycle();
    const auto status = m.status();
    EXPECT_EQ(status->mode, MappingMode::kLocalizing);
    if (status->localized && localized_at < 0) localized_at = k;
    if (status->localized) {
      EXPECT_NEAR(status->pose.x, truth.x, 0.05) << "scan " << k;
      EXPECT_NEAR(status->pose.y, truth.y, 0.05) << "scan " << k;
    }
  }
  ASSERT_GE(localized_at, 0);
  // Only localised poses went into the trajectory.
  EXPECT_EQ(m.status()->trajectory.size(), static_cast<size_t>(30 - localized_at));
  EXPECT_FALSE(m.status()->slam.has_value()) << "no SLAM view while localising";
}

TEST(MapperTest, GrowsARestoredSlamMapOnceLocalised) {
  SensorQueue q(64);
  MappingState restored;
  restored.slam_map = RoomMap();
  const size_t stored_nodes = restored.slam_map->nodes.size();
  Mapper m(MapperOptions(), &q, {});  // extend_loaded_maps by default
  auto session = m.SessionFor(std::move(restored));
  ASSERT_TRUE(session.ok()) << session.status();
  m.Swap(*std::move(session));
  EXPECT_EQ(m.status()->mode, MappingMode::kLocalizing);
  const auto segments = slam::testing::RoomSegments();
  const Rigid2 odometry_frame{5.0, 5.0, 1.0};
  int extending_at = -1;
  for (int k = 0; k < 60; ++k) {
    const Rigid2 truth{-1.0 + 0.04 * k, -0.5, 0.2 + 0.01 * k};
    sensors::LaserScan scan = slam::testing::SimulateScan(truth, segments, 360, 0.1 * k);
    const Rigid2 odometry = odometry_frame * truth;
    scan.robot_pose = {odometry.x, odometry.y, odometry.theta};
    scan.laser_pose = scan.robot_pose;
    std::vector<sensors::SensorMessage> batch = {scan};
    q.PushAll(&batch);
    m.Cycle();
    const auto status = m.status();
    if (status->mode == MappingMode::kExtending) {
      if (extending_at < 0) extending_at = k;
      // Mapping on in the loaded map's frame, from the localised pose.
      EXPECT_TRUE(status->localized);
      EXPECT_NEAR(status->pose.x, truth.x, 0.05) << "scan " << k;
      EXPECT_NEAR(status->pose.y, truth.y, 0.05) << "scan " << k;
      EXPECT_NEAR(status->pose.theta, truth.theta, 0.02) << "scan " << k;
    } else {
      EXPECT_EQ(extending_at, -1) << "back to " << static_cast<int>(status->mode);
    }
  }
  ASSERT_GE(extending_at, 0);
  ASSERT_LT(extending_at, 30);
  // The map is the builder's now: the stored nodes and the new ones.
  const auto status = m.status();
  ASSERT_TRUE(status->slam.has_value());
  EXPECT_GT(status->slam->num_nodes(), stored_nodes);
  EXPECT_EQ(m.state().slam_map, nullptr);
  EXPECT_EQ(m.state().localizer, nullptr);
}

}  // namespace
}  // namespace seekmap::runtime
