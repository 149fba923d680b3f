#include "drivers/sim/laser_sim.h"

#include <cmath>
#include <numbers>
#include <vector>

#include "gtest/gtest.h"

namespace seekmap::drivers::sim {
namespace {

// 10 x 10 m free at 0.05 m, closed by the grid border.
World Box() { return World("box", 200, 200, 0.05, std::vector<uint8_t>(200 * 200, 0)); }

TEST(LaserSimTest, BeamCountsAndAngles) {
  const World world = Box();
  LaserSim one_degree(&world, LaserSimOptions(), 1);
  EXPECT_EQ(one_degree.num_beams(), 181);
  EXPECT_DOUBLE_EQ(one_degree.angle_min_rad(), -std::numbers::pi / 2);
  EXPECT_NEAR(one_degree.angle_increment_rad(), std::numbers::pi / 180, 1e-15);
  EXPECT_NEAR(one_degree.angle_min_rad() + 180 * one_degree.angle_increment_rad(),
              std::numbers::pi / 2, 1e-12);
  LaserSimOptions half;
  half.angular_resolution_deg = 0.5;
  LaserSim half_degree(&world, half, 1);
  EXPECT_EQ(half_degree.num_beams(), 361);
  sensors::LaserScan scan;
  half_degree.Scan({5.0, 5.0, 0.0}, &scan);
  EXPECT_EQ(scan.ranges_m.size(), 361u);
  EXPECT_DOUBLE_EQ(scan.max_range_m, 8.0);
  EXPECT_DOUBLE_EQ(scan.angle_increment_rad, std::numbers::pi / 360);
  // Default mount: 0.1 m forward.
  EXPECT_DOUBLE_EQ(one_degree.mount().x, 0.1);
}

TEST(LaserSimTest, RangesAndNoReturn) {
  const World world = Box();
  LaserSimOptions options;
  options.range_noise_stddev_m = 0.0;
  LaserSim laser(&world, options, 1);
  sensors::LaserScan scan;
  laser.Scan({6.0, 5.0, 0.0}, &scan);
  EXPECT_NEAR(scan.ranges_m[90], 4.0, 1e-6);                        // forward to x = 10
  EXPECT_NEAR(scan.ranges_m[0], 5.0, 1e-6);                         // right to y = 0
  EXPECT_NEAR(scan.ranges_m[180], 5.0, 1e-6);                       // left to y = 10
  EXPECT_NEAR(scan.ranges_m[45], 4.0 * std::numbers::sqrt2, 1e-5);  // corner
  options.max_range_m = 4.5;
  LaserSim short_laser(&world, options, 1);
  short_laser.Scan({6.0, 5.0, 0.0}, &scan);
  EXPECT_NEAR(scan.ranges_m[90], 4.0, 1e-6);
  EXPECT_EQ(scan.ranges_m[0], 4.5f);  // no return: exactly max range
  EXPECT_EQ(scan.ranges_m[45], 4.5f);
}

TEST(LaserSimTest, NoiseIsSeededGaussian) {
  const World world = Box();
  LaserSimOptions options;
  options.range_noise_stddev_m = 0.02;
  LaserSim a(&world, options, 5);
  LaserSim b(&world, options, 5);
  LaserSim c(&world, options, 6);
  sensors::LaserScan sa, sb, sc;
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int i = 0; i < 50; ++i) {
    a.Scan({5.0, 5.0, 0.0}, &sa);
    b.Scan({5.0, 5.0, 0.0}, &sb);
    c.Scan({5.0, 5.0, 0.0}, &sc);
    EXPECT_EQ(sa.ranges_m, sb.ranges_m);
    EXPECT_NE(sa.ranges_m, sc.ranges_m);
    const double e = sa.ranges_m[90] - 5.0;
    sum += e;
    sum2 += e * e;
    ++n;
  }
  const double mean = sum / n;
  const double stddev = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(stddev, 0.02, 0.008);
}

TEST(LaserSimTest, ValidationNamesTheField) {
  LaserSimOptions options;
  options.angular_resolution_deg = 0.25;
  EXPECT_NE(std::string(options.Validate().message()).find("laser.angular_resolution_deg"),
            std::string::npos);
  options = LaserSimOptions();
  options.max_range_m = -1.0;
  EXPECT_NE(std::string(options.Validate().message()).find("laser.max_range_m"), std::string::npos);
  options = LaserSimOptions();
  options.scan_rate_hz = 0.0;
  EXPECT_NE(std::string(options.Validate().message()).find("laser.scan_rate_hz"),
            std::string::npos);
}

}  // namespace
}  // namespace seekmap::drivers::sim
