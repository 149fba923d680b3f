#include "core/slam/range_data.h"

#include <cmath>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::slam {
namespace {

sensors::LaserScan FourBeams() {
  sensors::LaserScan scan;
  scan.angle_min_rad = 0.0;
  scan.angle_increment_rad = M_PI / 2;
  scan.max_range_m = 81.9;
  scan.ranges_m = {2.0f, 81.83f, 40.0f, 0.01f};
  return scan;
}

TEST(RangeDataTest, ClassifiesReturnsMissesAndDropsShortReadings) {
  const RangeData data = ToRangeData(FourBeams(), RangeDataOptions{});
  ASSERT_EQ(data.returns.size(), 1u);
  EXPECT_NEAR(data.returns[0].x(), 2.0f, 1e-6);
  EXPECT_NEAR(data.returns[0].y(), 0.0f, 1e-6);
  // No return (81.83 near 81.9) and beyond the 30 m usable range: 5 m rays.
  ASSERT_EQ(data.misses.size(), 2u);
  EXPECT_NEAR(data.misses[0].y(), 5.0f, 1e-5);
  EXPECT_NEAR(data.misses[1].x(), -5.0f, 1e-5);
  EXPECT_TRUE(data.origin.isZero());
}

TEST(RangeDataTest, AppliesSensorOffsetFromScanPoses) {
  sensors::LaserScan scan = FourBeams();
  scan.has_poses = true;
  scan.robot_pose = {1.0, 1.0, M_PI / 2};
  // Laser 0.2 m ahead of the robot, looking backwards.
  scan.laser_pose = {1.0, 1.2, -M_PI / 2};
  const Rigid2 offset = SensorToTracking(scan);
  EXPECT_NEAR(offset.x, 0.2, 1e-12);
  EXPECT_NEAR(offset.y, 0.0, 1e-12);
  EXPECT_NEAR(std::abs(offset.theta), M_PI, 1e-12);
  const RangeData data = ToRangeData(scan, RangeDataOptions{});
  EXPECT_NEAR(data.origin.x(), 0.2f, 1e-6);
  ASSERT_EQ(data.returns.size(), 1u);
  EXPECT_NEAR(data.returns[0].x(), -1.8f, 1e-5);
}

TEST(RangeDataTest, VoxelFilterKeepsFirstPointPerVoxelInOrder) {
  const PointCloud points = {{0.01f, 0.01f}, {0.5f, 0.5f}, {0.02f, 0.02f}, {-0.01f, 0.0f}};
  const PointCloud filtered = VoxelFilter(points, 0.1);
  ASSERT_EQ(filtered.size(), 3u);
  EXPECT_EQ(filtered[0], points[0]);
  EXPECT_EQ(filtered[1], points[1]);
  EXPECT_EQ(filtered[2], points[3]);
}

TEST(RangeDataTest, AdaptiveVoxelFilterKeepsAtLeastMinNumPoints) {
  PointCloud points;
  for (int i = 0; i < 1000; ++i) points.emplace_back(0.005f * i, 0.0f);  // 5 m line.
  AdaptiveVoxelFilterOptions options;
  options.min_num_points = 100;
  options.max_length_m = 0.5;
  const PointCloud filtered = AdaptiveVoxelFilter(points, options);
  EXPECT_GE(filtered.size(), 100u);
  EXPECT_LT(filtered.size(), 200u);
  options.min_num_points = 2000;  // More than there are: unchanged.
  EXPECT_EQ(AdaptiveVoxelFilter(points, options).size(), points.size());
}

TEST(RangeDataTest, OptionsValidationNamesTheField) {
  RangeDataOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.adaptive_voxel_filter.min_num_points = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_THAT(error, ::testing::HasSubstr("adaptive_voxel_filter.min_num_points"));
}

}  // namespace
}  // namespace seekmap::slam
