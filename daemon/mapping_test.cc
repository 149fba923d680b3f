#include "daemon/mapping.h"

#include "gtest/gtest.h"

namespace seekmap::daemon {
namespace {

sensors::SensorMessage Scan(double x) {
  sensors::LaserScan s;
  s.has_poses = true;
  s.robot_pose = {x, 2 * x, 0.1};
  s.ranges_m = {1.0F, 2.0F};
  return s;
}

TEST(MappingTest, IntegratesMessagesAndPublishesSnapshots) {
  MessageQueue q(16);
  Mapping m(&q);
  std::vector<sensors::SensorMessage> batch = {Scan(1), Scan(2)};
  sensors::OdometryReading odom;
  odom.pose = {5, 6, 0.5};
  batch.emplace_back(odom);
  q.PushAll(&batch);
  m.Cycle();
  const auto snap = m.Get();
  EXPECT_EQ(snap->laser_scans, 2u);
  EXPECT_EQ(snap->odometry_readings, 3u);
  EXPECT_DOUBLE_EQ(snap->pose.x, 5.0);
}

TEST(MappingTest, CommandsRunOnTheOwnerAndSeeTheState) {
  MessageQueue q(16);
  Mapping m(&q);
  std::vector<sensors::SensorMessage> batch = {Scan(3)};
  q.PushAll(&batch);
  auto f = m.commands().Post<uint64_t>(
      [](MappingState& s) -> absl::StatusOr<uint64_t> { return s.laser_scans; });
  m.Cycle();
  auto r = AwaitCommand(f, std::chrono::milliseconds(100), "mapping");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, 1u);
}

TEST(MappingTest, ClosedQueueFailsPendingAndNewCommands) {
  MessageQueue q(16);
  Mapping m(&q);
  auto pending =
      m.commands().Post<bool>([](MappingState&) -> absl::StatusOr<bool> { return true; });
  m.commands().Close();
  EXPECT_EQ(pending.get().status().code(), absl::StatusCode::kUnavailable);
  auto late = m.commands().Post<bool>([](MappingState&) -> absl::StatusOr<bool> { return true; });
  EXPECT_EQ(late.get().status().code(), absl::StatusCode::kUnavailable);
}

TEST(MappingTest, UnansweredCommandTimesOut) {
  MessageQueue q(16);
  Mapping m(&q);
  auto f = m.commands().Post<bool>([](MappingState&) -> absl::StatusOr<bool> { return true; });
  auto r = AwaitCommand(f, std::chrono::milliseconds(5), "mapping");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kUnavailable);
}

TEST(MappingStateTest, SerialisationRoundTripsAndRejectsUnknownVersions) {
  MappingState s;
  s.laser_scans = 7;
  s.odometry_readings = 9;
  s.pose = {1, 2, 3};
  s.trajectory = {{1, 1, 0}, {2, 2, 0.5}};
  const std::string blob = SerializeMappingState(s);
  auto back = ParseMappingState(kMappingFormatVersion, blob);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->laser_scans, 7u);
  ASSERT_EQ(back->trajectory.size(), 2u);
  EXPECT_DOUBLE_EQ(back->trajectory[1].theta, 0.5);
  EXPECT_TRUE(ParseMappingState(0, "").ok());
  EXPECT_EQ(ParseMappingState(99, blob).status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(ParseMappingState(kMappingFormatVersion, "\xff\xff garbage").status().code(),
            absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace seekmap::daemon
