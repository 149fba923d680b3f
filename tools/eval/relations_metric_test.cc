#include "tools/eval/relations_metric.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "gtest/gtest.h"

namespace seekmap::eval {
namespace {

// Full precision, unlike std::to_string.
std::string Num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  return buffer;
}

RelationsResult EvaluateOrDie(const std::string& relations_text, const std::string& poses_text,
                              const RelationsOptions& options = {}) {
  auto relations = ParseRelations(relations_text, "r.txt");
  EXPECT_TRUE(relations.ok()) << relations.status();
  auto poses = ParsePoses(poses_text, "p.txt");
  EXPECT_TRUE(poses.ok()) << poses.status();
  auto result = EvaluateRelations(*relations, *poses, options);
  EXPECT_TRUE(result.ok()) << result.status();
  return result.ok() ? *result : RelationsResult{};
}

TEST(RelationsMetricTest, IdentityPosesAgainstZeroRelationsHaveZeroError) {
  const RelationsResult r = EvaluateOrDie(
      "# comment\n"
      "1.000000 2.000000 0 0 0 0 0 0\n"
      "\n"
      "2.000000 3.000000 0 0 0 0 0 0\n",
      "1.000000 0 0 0\n2.000000 0 0 0\n3.000000 0 0 0\n");
  EXPECT_EQ(r.num_relations, 2);
  EXPECT_EQ(r.num_used, 2);
  EXPECT_EQ(r.num_exact_matches, 4);
  EXPECT_EQ(r.translational_m.mean, 0.0);
  EXPECT_EQ(r.translational_m.max, 0.0);
  EXPECT_EQ(r.rotational_deg.mean, 0.0);
  EXPECT_TRUE(r.missing.empty());
}

TEST(RelationsMetricTest, KnownOffsetInTheFrameOfT1) {
  // P(1) faces +y; P(2) is 1 m further along +y and turned by 0.1 rad, so
  // delta = (1, 0, 0.1) in P(1)'s frame. The relation claims (1, 0.3, 0.1
  // - 2 deg) in that frame: errors 0.3 m and 2 deg.
  const double yaw = 0.1 - 2.0 * M_PI / 180.0;
  const RelationsResult r =
      EvaluateOrDie("10.5 11.5 1.0 0.3 0 0 0 " + Num(yaw) + "\n" + "10.5 10.5 0 0 0 0 0 0\n",
                    "10.5 2.0 3.0 1.5707963267948966\n11.5 2.0 4.0 1.6707963267948966\n");
  EXPECT_EQ(r.num_used, 2);
  EXPECT_NEAR(r.translational_m.max, 0.3, 1e-9);
  EXPECT_NEAR(r.translational_m.mean, 0.15, 1e-9);
  EXPECT_NEAR(r.translational_m.std, 0.15, 1e-9);
  EXPECT_NEAR(r.translational_m2.mean, 0.045, 1e-9);
  EXPECT_NEAR(r.rotational_deg.max, 2.0, 1e-5);
  EXPECT_NEAR(r.rotational_deg2.max, 4.0, 1e-4);
}

TEST(RelationsMetricTest, RotationalErrorWrapsAroundPi) {
  // Estimated motion +179 deg, relation -179 deg: 2 deg apart, not 358.
  const double d = M_PI / 180.0;
  const RelationsResult r =
      EvaluateOrDie("0 1 0 0 0 0 0 " + Num(-179 * d) + "\n",
                    "0 0 0 " + Num(-170 * d) + "\n1 0 0 " + Num(9 * d) + "\n");
  EXPECT_NEAR(r.rotational_deg.max, 2.0, 1e-4);
}

TEST(RelationsMetricTest, MatchesDifferentlyFormattedTimestampsByValue) {
  const RelationsResult r =
      EvaluateOrDie("90.2396 90.719599 0.5 0 0 0 0 0\n", "90.239599 0 0 0\n90.719599 0.5 0 0\n");
  EXPECT_EQ(r.num_used, 1);
  EXPECT_EQ(r.num_exact_matches, 1);
  EXPECT_EQ(r.num_tolerance_matches, 1);
  EXPECT_NEAR(r.translational_m.max, 0.0, 1e-12);
}

TEST(RelationsMetricTest, MissingTimestampsAreAnErrorUnlessAllowed) {
  auto relations = ParseRelations(
      "1.0 2.0 0 0 0 0 0 0\n"
      "2.0 3.0 0 0 0 0 0 0\n"
      "2.0 2.00015 0 0 0 0 0 0\n",  // 1.5e-4 s off: beyond the tolerance.
      "r.txt");
  ASSERT_TRUE(relations.ok());
  auto poses = ParsePoses("1.0 0 0 0\n2.0 0 0 0\n", "p.txt");
  ASSERT_TRUE(poses.ok());
  auto strict = EvaluateRelations(*relations, *poses);
  ASSERT_FALSE(strict.ok());
  EXPECT_NE(strict.status().message().find("2 of 3"), std::string::npos) << strict.status();
  EXPECT_NE(strict.status().message().find("line 2"), std::string::npos) << strict.status();
  RelationsOptions allow;
  allow.allow_missing = true;
  auto lenient = EvaluateRelations(*relations, *poses, allow);
  ASSERT_TRUE(lenient.ok()) << lenient.status();
  EXPECT_EQ(lenient->num_used, 1);
  ASSERT_EQ(lenient->missing.size(), 2u);
  EXPECT_EQ(lenient->missing[0].line, 2);
  EXPECT_FALSE(lenient->missing[0].t1_missing);
  EXPECT_TRUE(lenient->missing[0].t2_missing);
  EXPECT_EQ(lenient->missing[1].line, 3);
  EXPECT_NE(FormatRelationsReport(*lenient).find("line 3"), std::string::npos);
  // No relation usable at all is an error even when missing ones are allowed.
  auto none = EvaluateRelations(*relations, {}, allow);
  EXPECT_FALSE(none.ok());
}

TEST(RelationsMetricTest, MalformedLinesNameFileAndLine) {
  auto relations = ParseRelations("1 2 0 0 0 0 0 0\n\n1 2 0 0 0 0 0\n", "intel.relations");
  ASSERT_FALSE(relations.ok());
  EXPECT_NE(relations.status().message().find("intel.relations:3:"), std::string::npos)
      << relations.status();
  auto poses = ParsePoses("1 0 0 0\r\n2 0 x 0\r\n", "poses.txt");
  ASSERT_FALSE(poses.ok());
  EXPECT_NE(poses.status().message().find("poses.txt:2:"), std::string::npos) << poses.status();
  EXPECT_NE(poses.status().message().find("'x'"), std::string::npos) << poses.status();
  auto nan = ParsePoses("1 0 nan 0\n", "poses.txt");
  EXPECT_FALSE(nan.ok());
  auto duplicate = ParsePoses("1.5 0 0 0\n1.5 1 0 0\n", "poses.txt");
  ASSERT_FALSE(duplicate.ok());
  EXPECT_NE(duplicate.status().message().find("poses.txt:2:"), std::string::npos);
}

TEST(RelationsMetricTest, ReportHasTheTable) {
  const RelationsResult r = EvaluateOrDie("1 2 1 0 0 0 0 0\n", "1 0 0 0\n2 0 0 0\n");
  const std::string report = FormatRelationsReport(r);
  EXPECT_NE(report.find("translational error [m]"), std::string::npos) << report;
  EXPECT_NE(report.find("rotational error [deg]"), std::string::npos) << report;
  EXPECT_NE(report.find("relations used: 1 of 1"), std::string::npos) << report;
}

}  // namespace
}  // namespace seekmap::eval
