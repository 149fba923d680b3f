#include "core/slam/local_slam.h"

#include <cmath>
#include <random>

#include "absl/strings/str_cat.h"
#include "core/slam/testing/synthetic_room.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::slam {
namespace {

// The robot's true pose at step k: a loop through the room.
Rigid2 TruePose(int k) {
  const double t = 0.05 * k;
  return Rigid2{-2.5 + 2.0 * std::cos(t) + 2.0, -0.8 + 1.2 * std::sin(t), NormalizeAngle(t + 1.6)};
}

TEST(LocalSlamTest, TracksSyntheticRoomWithDriftingOdometry) {
  LocalSlamOptions options;
  options.submaps.num_range_data = 20;
  LocalSlam slam(options);
  const auto segments = testing::RoomSegments();
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.005);
  Rigid2 odometry = TruePose(0);
  const Rigid2 first = TruePose(0);
  int num_inserted = 0;
  double sum_abs_theta_error = 0.0, sum_translation_error = 0.0;
  std::optional<SubmapId> last_finished;
  for (int k = 0; k < 120; ++k) {
    if (k > 0) {
      // Odometry: true increment scaled by 1.05, rotation biased 0.01 rad.
      const Rigid2 d = Between(TruePose(k - 1), TruePose(k));
      odometry = odometry * Rigid2{1.05 * d.x + noise(rng), 1.05 * d.y + noise(rng),
                                   d.theta + 0.01 + noise(rng)};
    }
    sensors::LaserScan scan = testing::SimulateScan(TruePose(k), segments, 360, 0.2 * k);
    scan.timestamp_text = absl::StrCat(k);
    scan.robot_pose = {odometry.x, odometry.y, odometry.theta};
    scan.laser_pose = scan.robot_pose;
    const absl::StatusOr<LocalSlamResult> result = slam.AddScan(scan);
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_EQ(result->timestamp_text, scan.timestamp_text);
    const Rigid2 expected = Between(first, TruePose(k));
    EXPECT_NEAR(result->local_pose.x, expected.x, 0.03) << "scan " << k;
    EXPECT_NEAR(result->local_pose.y, expected.y, 0.03) << "scan " << k;
    const double theta_error = NormalizeAngle(result->local_pose.theta - expected.theta);
    EXPECT_NEAR(theta_error, 0.0, 0.02) << "scan " << k;
    sum_abs_theta_error += std::abs(theta_error);
    sum_translation_error +=
        std::hypot(result->local_pose.x - expected.x, result->local_pose.y - expected.y);
    if (result->insertion.has_value()) {
      EXPECT_EQ(result->insertion->node_id.value, num_inserted);
      const Node& node = slam.node(result->insertion->node_id);
      EXPECT_EQ(node.timestamp_text, scan.timestamp_text);
      EXPECT_FALSE(node.range_data.returns.empty());
      ++num_inserted;
      if (result->insertion->finished_submap.has_value()) {
        last_finished = result->insertion->finished_submap;
      }
    }
  }
  // Odometry is off by 5% and 0.57 deg per scan; local SLAM must do far
  // better on average.
  EXPECT_LT(sum_abs_theta_error / 120, 0.006);
  EXPECT_LT(sum_translation_error / 120, 0.015);
  EXPECT_EQ(slam.num_nodes(), num_inserted);
  EXPECT_GT(num_inserted, 50);
  ASSERT_TRUE(last_finished.has_value());
  EXPECT_TRUE(slam.submaps().submap(*last_finished).finished());
}

TEST(LocalSlamTest, CreateRejectsInvalidOptionsNamingTheField) {
  LocalSlamOptions options;
  options.correlative_scan_matcher.linear_search_window_m = -1.0;
  const auto slam = LocalSlam::Create(options);
  ASSERT_FALSE(slam.ok());
  EXPECT_THAT(std::string(slam.status().message()),
              ::testing::HasSubstr("correlative_scan_matcher.linear_search_window_m"));
}

TEST(LocalSlamTest, UsesOdometryReadingsForScansWithoutPoses) {
  LocalSlam slam{LocalSlamOptions{}};
  const auto segments = testing::RoomSegments();
  for (int k = 0; k < 30; ++k) {
    const Rigid2 truth{-1.0 + 0.05 * k, 0.2, 0.0};
    sensors::OdometryReading odometry;
    odometry.timestamp_s = 0.2 * k - 0.1;
    odometry.pose = {-1.0 + 0.05 * k - 0.025, 0.2, 0.0};
    slam.AddOdometry(odometry);
    odometry.timestamp_s = 0.2 * k + 0.1;
    odometry.pose = {-1.0 + 0.05 * k + 0.025, 0.2, 0.0};
    slam.AddOdometry(odometry);
    sensors::LaserScan scan = testing::SimulateScan(truth, segments, 360, 0.2 * k);
    scan.has_poses = false;
    const auto result = slam.AddScan(scan);
    ASSERT_TRUE(result.ok());
    EXPECT_NEAR(result->local_pose.x, 0.05 * k, 0.02);
    EXPECT_NEAR(result->local_pose.y, 0.0, 0.02);
  }
}

TEST(LocalSlamTest, RejectsNonFiniteScan) {
  LocalSlam slam{LocalSlamOptions{}};
  sensors::LaserScan scan;
  scan.timestamp_s = NAN;
  EXPECT_FALSE(slam.AddScan(scan).ok());
}

}  // namespace
}  // namespace seekmap::slam
