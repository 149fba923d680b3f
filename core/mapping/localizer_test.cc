#include "core/mapping/localizer.h"

#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "core/slam/testing/synthetic_room.h"
#include "gtest/gtest.h"

namespace seekmap::mapping {
namespace {

using slam::testing::RoomSegments;
using slam::testing::SimulateScan;

// The room mapped from exact poses on an ellipse (the map frame is the
// room's frame).
std::shared_ptr<const FrozenMap> RoomMap() {
  auto map = std::make_shared<FrozenMap>();
  const auto segments = RoomSegments();
  for (int k = 0; k < 80; ++k) {
    const double a = 2.0 * M_PI * k / 80.0;
    FrozenMapNode& node = map->nodes.emplace_back();
    node.timestamp_s = k;
    node.pose = Rigid2{2.2 * std::cos(a), 1.2 * std::sin(a), a + M_PI / 2};
    node.range_data =
        slam::ToRangeData(SimulateScan(node.pose, segments), slam::RangeDataOptions{});
  }
  return map;
}

// A scan at `truth` whose odometry pose (the scan's own robot pose, as
// FLASER) is `odometry`.
sensors::LaserScan ScanAt(const Rigid2& truth, const Rigid2& odometry, double t) {
  static const auto segments = RoomSegments();
  sensors::LaserScan scan = SimulateScan(truth, segments, 360, t);
  scan.has_poses = true;
  scan.robot_pose = {odometry.x, odometry.y, odometry.theta};
  scan.laser_pose = scan.robot_pose;
  scan.timestamp_text = std::to_string(t);
  return scan;
}

// A path the map was not built from: a smaller ellipse, the other way.
Rigid2 PathPose(int k) {
  const double a = -2.0 * M_PI * k / 120.0;
  return Rigid2{1.4 * std::cos(a) - 0.5, 0.8 * std::sin(a), a - M_PI / 2};
}

double Distance(const Rigid2& a, const Rigid2& b) { return std::hypot(a.x - b.x, a.y - b.y); }
double AngleError(const Rigid2& a, const Rigid2& b) {
  return std::abs(NormalizeAngle(a.theta - b.theta));
}

TEST(LocalizerTest, RefusesAnEmptyMapAndBadOptions) {
  EXPECT_EQ(Localizer::Create({}, std::make_shared<FrozenMap>(), nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Localizer::Create({}, nullptr, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
  LocalizerOptions bad;
  bad.lost_after_bad_scans = 0;
  auto created = Localizer::Create(bad, RoomMap(), nullptr);
  ASSERT_FALSE(created.ok());
  EXPECT_NE(created.status().message().find("lost_after_bad_scans"), std::string::npos);
}

TEST(LocalizerTest, TracksFromAKnownStartDespiteOdometryDrift) {
  auto localizer = Localizer::Create({}, RoomMap(), nullptr);
  ASSERT_TRUE(localizer.ok()) << localizer.status();
  (*localizer)->SetPose(PathPose(0));
  // Odometry that over-estimates motion by 5% and turns 2 deg per step too
  // far (accumulated in its own frame).
  Rigid2 odometry = PathPose(0);
  double worst = 0.0, worst_angle = 0.0;
  for (int k = 0; k < 120; ++k) {
    if (k > 0) {
      Rigid2 step = Between(PathPose(k - 1), PathPose(k));
      step.x *= 1.05;
      step.y *= 1.05;
      step.theta += 2.0 * M_PI / 180.0;
      odometry = odometry * step;
    }
    auto result = (*localizer)->AddScan(ScanAt(PathPose(k), odometry, 0.1 * k));
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_TRUE(result->localized) << "scan " << k << " score " << result->score;
    worst = std::max(worst, Distance(result->pose, PathPose(k)));
    worst_angle = std::max(worst_angle, AngleError(result->pose, PathPose(k)));
  }
  EXPECT_LT(worst, 0.05);
  EXPECT_LT(worst_angle, 1.5 * M_PI / 180.0);
  const LocalizerStats stats = (*localizer)->Stats();
  EXPECT_EQ(stats.scans, 120);
  EXPECT_EQ(stats.tracked_scans, 120);
  EXPECT_EQ(stats.times_lost, 0);
  EXPECT_EQ(stats.relocalization_searches, 0);
}

TEST(LocalizerTest, FindsAnUnknownStartByGlobalSearch) {
  auto localizer = Localizer::Create({}, RoomMap(), nullptr);
  ASSERT_TRUE(localizer.ok()) << localizer.status();
  // The odometry frame has nothing to do with the map frame.
  const Rigid2 odometry_frame{10.0, -3.0, 2.0};
  int first_localized = -1;
  for (int k = 0; k < 40; ++k) {
    auto result = (*localizer)->AddScan(ScanAt(PathPose(k), odometry_frame * PathPose(k), 0.1 * k));
    ASSERT_TRUE(result.ok());
    if (result->localized && first_localized < 0) first_localized = k;
    if (first_localized >= 0) {
      EXPECT_TRUE(result->localized);
      EXPECT_LT(Distance(result->pose, PathPose(k)), 0.05) << "scan " << k;
      EXPECT_LT(AngleError(result->pose, PathPose(k)), 1.5 * M_PI / 180.0);
    }
  }
  // A search on the first scan (it may find nothing above the score
  // threshold: then again relocalize_every_n_scans later), then
  // confirm_after_good_scans matches.
  const LocalizerOptions defaults;
  EXPECT_GE(first_localized, 0);
  EXPECT_LE(first_localized, defaults.relocalize_every_n_scans + defaults.confirm_after_good_scans);
  EXPECT_GE((*localizer)->Stats().relocalizations, 1);
}

TEST(LocalizerTest, NoticesAKidnapAndRelocalises) {
  auto localizer = Localizer::Create({}, RoomMap(), nullptr);
  ASSERT_TRUE(localizer.ok());
  (*localizer)->SetPose(PathPose(0));
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE((*localizer)->AddScan(ScanAt(PathPose(k), PathPose(k), 0.1 * k)).ok());
  }
  ASSERT_TRUE((*localizer)->localized());
  // Carried elsewhere with the wheels still: odometry stays at PathPose(9).
  const Rigid2 elsewhere{2.8, -1.6, 2.5};
  bool lost = false;
  int k = 10;
  for (; k < 160; ++k) {
    auto result = (*localizer)->AddScan(ScanAt(elsewhere, PathPose(9), 0.1 * k));
    ASSERT_TRUE(result.ok());
    if (!result->localized) lost = true;
    if (lost && result->localized) break;
  }
  ASSERT_TRUE(lost);
  ASSERT_LT(k, 160) << "never relocalised";
  auto result = (*localizer)->AddScan(ScanAt(elsewhere, PathPose(9), 0.1 * k + 0.1));
  ASSERT_TRUE(result.ok());
  EXPECT_TRUE(result->localized);
  EXPECT_LT(Distance(result->pose, elsewhere), 0.05);
  EXPECT_EQ((*localizer)->Stats().times_lost, 1);
}

TEST(LocalizerTest, RelocalisationRunsOnTheSchedule) {
  std::vector<std::function<void()>> tasks;
  auto localizer = Localizer::Create(
      {}, RoomMap(), [&tasks](std::function<void()> task) { tasks.push_back(std::move(task)); });
  ASSERT_TRUE(localizer.ok());
  // From scan 2 on (scan 0 happens to score just below min_score).
  auto first = (*localizer)->AddScan(ScanAt(PathPose(2), PathPose(2), 0.2));
  ASSERT_TRUE(first.ok());
  EXPECT_FALSE(first->localized);
  ASSERT_EQ(tasks.size(), 1u);
  // More scans arrive while the search is pending: no second search.
  for (int k = 3; k < 8; ++k) {
    ASSERT_TRUE((*localizer)->AddScan(ScanAt(PathPose(k), PathPose(k), 0.1 * k)).ok());
  }
  EXPECT_EQ(tasks.size(), 1u);
  tasks[0]();
  // The result, found for scan 2, is carried to scan 8 by the odometry.
  LocalizationResult result;
  for (int k = 8; k < 12; ++k) {
    auto r = (*localizer)->AddScan(ScanAt(PathPose(k), PathPose(k), 0.1 * k));
    ASSERT_TRUE(r.ok());
    result = *r;
    EXPECT_LT(Distance(result.pose, PathPose(k)), 0.05) << "scan " << k;
  }
  EXPECT_TRUE(result.localized);
  // The localizer may go away while a task is queued: tasks keep what they use.
  ASSERT_TRUE((*localizer)->AddScan(ScanAt(Rigid2{3.0, 2.0, 0.0}, PathPose(11), 2.0)).ok());
  localizer->reset();
  for (auto& task : tasks) task();
}

// Two equal rooms 12 m x 3 m, 20 m apart, seen by a laser that reaches
// 4 m; only room A has a cupboard on its north wall (x 8..9.5, y 2.4..3).
constexpr double kRoomBOffsetY = 20.0;

std::vector<slam::testing::Segment> LookAlikeRooms() {
  std::vector<slam::testing::Segment> s;
  for (double y0 : {0.0, kRoomBOffsetY}) {
    s.push_back({{0.0, y0}, {12.0, y0}});
    s.push_back({{12.0, y0}, {12.0, y0 + 3.0}});
    s.push_back({{12.0, y0 + 3.0}, {0.0, y0 + 3.0}});
    s.push_back({{0.0, y0 + 3.0}, {0.0, y0}});
  }
  s.push_back({{8.0, 2.4}, {9.5, 2.4}});
  s.push_back({{9.5, 2.4}, {9.5, 3.0}});
  s.push_back({{8.0, 2.4}, {8.0, 3.0}});
  return s;
}

sensors::LaserScan ShortRangeScan(const Rigid2& truth, const Rigid2& odometry, double t) {
  static const auto world = LookAlikeRooms();
  sensors::LaserScan scan = SimulateScan(truth, world, 360, t);
  for (float& r : scan.ranges_m) {
    if (r > 4.0f) r = 81.83f;  // beyond reach: no return
  }
  scan.robot_pose = {odometry.x, odometry.y, odometry.theta};
  scan.laser_pose = scan.robot_pose;
  scan.timestamp_text = std::to_string(t);
  return scan;
}

std::shared_ptr<const FrozenMap> LookAlikeMap() {
  auto map = std::make_shared<FrozenMap>();
  int k = 0;
  for (double y0 : {0.0, kRoomBOffsetY}) {
    for (double x = 0.5; x <= 11.5; x += 0.25) {
      for (double y : {0.7, 2.3}) {
        FrozenMapNode& node = map->nodes.emplace_back();
        node.timestamp_s = k++;
        node.pose = Rigid2{x, y0 + y, 0.0};
        node.range_data = slam::ToRangeData(ShortRangeScan(node.pose, node.pose, node.timestamp_s),
                                            slam::RangeDataOptions{});
      }
    }
  }
  return map;
}

TEST(LocalizerTest, KeepsTwoLookAlikeRoomsUntilMotionTellsThemApart) {
  auto localizer = Localizer::Create({}, LookAlikeMap(), nullptr);
  ASSERT_TRUE(localizer.ok()) << localizer.status();
  // The robot starts at the west end of room A (where A and B look the
  // same), start unknown, and drives east past the cupboard.
  const Rigid2 odometry_frame{-3.0, 7.0, 0.5};
  int first_ambiguous = -1, first_localized = -1, k = 0;
  for (; k < 190; ++k) {
    const Rigid2 truth{1.5 + 0.05 * k, 1.5, 0.0};
    auto result = (*localizer)->AddScan(ShortRangeScan(truth, odometry_frame * truth, 0.1 * k));
    ASSERT_TRUE(result.ok());
    if (result->ambiguous()) {
      if (first_ambiguous < 0) first_ambiguous = k;
      EXPECT_FALSE(result->localized) << "scan " << k;
    }
    if (result->localized) {
      first_localized = k;
      EXPECT_EQ(result->hypotheses, 1);
      EXPECT_LT(Distance(result->pose, truth), 0.1) << "scan " << k;
      break;
    }
  }
  // Ambiguous from the first search on: both rooms are kept ...
  ASSERT_GE(first_ambiguous, 0);
  EXPECT_LT(first_ambiguous, 10);
  // ... until the cupboard comes within reach (x >= 4.5: 4 m from it).
  ASSERT_GE(first_localized, 0) << "never localised";
  EXPECT_GT(1.5 + 0.05 * first_localized, 4.4);
  EXPECT_GT((*localizer)->Stats().ambiguous_scans, 50);
}

}  // namespace
}  // namespace seekmap::mapping
