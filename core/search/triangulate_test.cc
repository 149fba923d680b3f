#include "core/search/triangulate.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "Eigen/Eigenvalues"

namespace seekmap::search {
namespace {

using ::testing::HasSubstr;

BearingRay Towards(double x, double y, double tx, double ty, double sigma = 0.02) {
  BearingRay r;
  r.x_m = x;
  r.y_m = y;
  r.bearing_rad = std::atan2(ty - y, tx - x);
  r.bearing_sigma_rad = sigma;
  return r;
}

TEST(TriangulateTest, TwoCrossingRaysMeetAtTheObject) {
  const auto p = Triangulate({Towards(0, 0, 2, 1), Towards(4, 0, 2, 1)});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_NEAR(p->x_m, 2.0, 1e-9);
  EXPECT_NEAR(p->y_m, 1.0, 1e-9);
  EXPECT_EQ(p->rays, 2);
  // Both rays at 2.24 m with 0.02 rad: about 4.5 cm across each ray; the
  // rays cross at 53 degrees, so the depth along them is less certain.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> e(p->covariance);
  EXPECT_GT(std::sqrt(e.eigenvalues()(0)), 0.02);
  EXPECT_LT(std::sqrt(e.eigenvalues()(1)), 0.15);
}

TEST(TriangulateTest, OneRayWithARangeIsEnough) {
  BearingRay r = Towards(1, 1, 4, 5);
  r.range_m = 5.0;
  r.range_sigma_m = 0.05;
  const auto p = Triangulate({r});
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_NEAR(p->x_m, 4.0, 1e-9);
  EXPECT_NEAR(p->y_m, 5.0, 1e-9);
  EXPECT_EQ(p->ranged, 1);
  // Along the ray the range's 5 cm, across it 0.02 rad x 5 m = 10 cm.
  const Eigen::Vector2d u(0.6, 0.8), n(-0.8, 0.6);
  EXPECT_NEAR(std::sqrt(u.dot(p->covariance * u)), 0.05, 1e-6);
  EXPECT_NEAR(std::sqrt(n.dot(p->covariance * n)), 0.10, 1e-6);
}

TEST(TriangulateTest, NoisyRaysFromManyStopsAverageTheNoiseAway) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<BearingRay> rays;
  for (int i = 0; i < 6; ++i) {
    BearingRay r = Towards(std::cos(i) * 3, std::sin(i) * 3 - 1, 0.5, 0.2);
    r.bearing_rad += noise(rng);
    rays.push_back(r);
  }
  const auto p = Triangulate(rays);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_NEAR(p->x_m, 0.5, 0.08);
  EXPECT_NEAR(p->y_m, 0.2, 0.08);
  // The error is consistent with the covariance (within 3 sigma).
  const Eigen::Vector2d error(p->x_m - 0.5, p->y_m - 0.2);
  EXPECT_LT(error.dot(p->covariance.inverse() * error), 9.0 * 2);
}

TEST(TriangulateTest, RaysThatFixNoPointAreRefusedWithTheReason) {
  EXPECT_THAT(std::string(Triangulate({}).status().message()), HasSubstr("no ray"));
  const auto one = Triangulate({Towards(0, 0, 1, 1)});
  EXPECT_EQ(one.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(one.status().message()), HasSubstr("without range"));
  const auto parallel = Triangulate({Towards(0, 0, 10, 0), Towards(0, 0.1, 10, 0.1)});
  EXPECT_THAT(std::string(parallel.status().message()), HasSubstr("nearly parallel"));
  // Diverging rays meet behind one of them.
  const auto behind = Triangulate({Towards(0, 0, -1, 1), Towards(1, 0, 2, 1)});
  EXPECT_THAT(std::string(behind.status().message()), HasSubstr("behind ray"));
  BearingRay bad = Towards(0, 0, 1, 0);
  bad.bearing_sigma_rad = 0.0;
  EXPECT_THAT(std::string(Triangulate({bad, Towards(1, 1, 1, 0)}).status().message()),
              HasSubstr("ray 0"));
}

}  // namespace
}  // namespace seekmap::search
