#include "core/slam/motion_filter.h"

#include <cmath>

#include "gtest/gtest.h"

namespace seekmap::slam {
namespace {

TEST(MotionFilterTest, InsertsOnDistanceAngleOrTime) {
  MotionFilterOptions options;
  options.max_time_s = 5.0;
  options.max_distance_m = 0.2;
  options.max_angle_rad = 0.1;
  MotionFilter filter(options);
  EXPECT_FALSE(filter.IsSimilar(0.0, Rigid2{}));  // First scan is always new.
  EXPECT_TRUE(filter.IsSimilar(1.0, Rigid2{0.1, 0.1, 0.05}));
  EXPECT_FALSE(filter.IsSimilar(1.2, Rigid2{0.25, 0.0, 0.0}));  // Moved 0.25 m.
  EXPECT_TRUE(filter.IsSimilar(1.4, Rigid2{0.3, 0.0, 0.09}));
  EXPECT_FALSE(filter.IsSimilar(1.6, Rigid2{0.25, 0.0, -0.11}));  // Turned.
  EXPECT_FALSE(filter.IsSimilar(6.7, Rigid2{0.25, 0.0, -0.11}));  // Time.
  // Angle differences are wrapped.
  EXPECT_FALSE(filter.IsSimilar(6.8, Rigid2{0.25, 0.0, M_PI - 0.01}));
  EXPECT_TRUE(filter.IsSimilar(6.9, Rigid2{0.25, 0.0, -M_PI + 0.01}));
  EXPECT_EQ(filter.num_total(), 8);
  EXPECT_EQ(filter.num_different(), 5);
}

TEST(MotionFilterTest, Validation) {
  MotionFilterOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.max_distance_m = -1.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_distance_m"), std::string::npos);
}

}  // namespace
}  // namespace seekmap::slam
