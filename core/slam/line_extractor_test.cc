#include "core/slam/line_extractor.h"

#include <random>

#include "core/slam/testing/synthetic_room.h"
#include "gtest/gtest.h"

namespace seekmap::slam {
namespace {

double DistanceToSegmentLine(const Eigen::Vector2d& p, const testing::Segment& s) {
  const Eigen::Vector2d d = (s.b - s.a).normalized();
  const Eigen::Vector2d v = p - s.a;
  const double along = std::clamp(v.dot(d), 0.0, (s.b - s.a).norm());
  return (v - along * d).norm();
}

TEST(LineExtractorTest, NoisyStraightWallIsOneSegment) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i <= 100; ++i) points.emplace_back(2.0 + noise(rng), -1.0 + 0.02 * i);
  const auto lines = ExtractLines(points, {}, LineExtractorOptions{});
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NEAR(lines[0].length(), 2.0, 0.03);
  EXPECT_NEAR(lines[0].start.x(), 2.0, 0.01);
  EXPECT_NEAR(lines[0].start.y(), -1.0, 0.02);
  EXPECT_NEAR(lines[0].end.y(), 1.0, 0.02);
  EXPECT_NEAR(lines[0].rms_residual_m, 0.005, 0.002);
  EXPECT_EQ(lines[0].num_points, 101);
  EXPECT_EQ(lines[0].first_beam, 0);
  EXPECT_EQ(lines[0].last_beam, 100);
}

TEST(LineExtractorTest, CornerSplitsAndGapSeparates) {
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i <= 50; ++i) points.emplace_back(1.0 + 0.02 * i, 1.0);  // along x
  for (int i = 1; i <= 50; ++i) points.emplace_back(2.0, 1.0 + 0.02 * i);  // corner, up y
  for (int i = 0; i <= 40; ++i) points.emplace_back(4.0, 2.0 + 0.02 * i);  // after a 2 m gap
  const auto lines = ExtractLines(points, {}, LineExtractorOptions{});
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NEAR((lines[0].end - Eigen::Vector2d(2.0, 1.0)).norm(), 0.0, 0.03);
  EXPECT_NEAR((lines[1].start - Eigen::Vector2d(2.0, 1.0)).norm(), 0.0, 0.03);
  EXPECT_NEAR(lines[2].length(), 0.8, 0.02);
  for (const auto& line : lines) EXPECT_LT(line.rms_residual_m, 1e-3);
}

TEST(LineExtractorTest, SyntheticRoomScanLinesLieOnTheWalls) {
  const auto segments = testing::RoomSegments();
  const Rigid2 pose{0.3, -0.4, 0.2};
  const sensors::LaserScan scan = testing::SimulateScan(pose, segments, 720);
  const auto lines = ExtractLines(scan, LineExtractorOptions{});
  ASSERT_GE(lines.size(), 6u);
  double total_length = 0.0;
  for (const LineSegment& laser_line : lines) {
    const LineSegment world = laser_line.Transformed(pose);
    for (const Eigen::Vector2d& end : {world.start, world.end}) {
      double best = 1e9;
      for (const auto& s : segments) best = std::min(best, DistanceToSegmentLine(end, s));
      EXPECT_LT(best, 0.03) << "endpoint " << end.transpose();
    }
    EXPECT_LT(laser_line.rms_residual_m, 0.01);
    total_length += laser_line.length();
  }
  // Most of the visible wall length is covered (perimeter 26 m, part hidden).
  EXPECT_GT(total_length, 15.0);
}

TEST(LineExtractorTest, NoReturnsGiveNoLines) {
  sensors::LaserScan scan;
  scan.angle_min_rad = -M_PI / 2;
  scan.angle_increment_rad = M_PI / 180;
  scan.max_range_m = 81.9;
  scan.ranges_m.assign(181, 81.83f);
  EXPECT_TRUE(ExtractLines(scan, LineExtractorOptions{}).empty());
}

}  // namespace
}  // namespace seekmap::slam
