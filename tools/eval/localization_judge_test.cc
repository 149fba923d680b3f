#include "tools/eval/localization_judge.h"

#include <cmath>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "gtest/gtest.h"

namespace seekmap::eval {
namespace {

TimedPose At(double t, const Rigid2& pose) {
  TimedPose p;
  p.timestamp_text = absl::StrFormat("%.6f", t);
  p.timestamp = t;
  p.pose = pose;
  return p;
}

// A curved trajectory (positions spread in both axes).
std::vector<TimedPose> Trajectory(int n) {
  std::vector<TimedPose> poses;
  for (int i = 0; i < n; ++i) {
    const double s = 0.1 * i;
    poses.push_back(At(s, {3.0 * std::cos(s), 2.0 * std::sin(s), s + M_PI / 2}));
  }
  return poses;
}

TEST(ToMapFrameTest, TakesEachPoseByTheTransformWhereItIs) {
  // The map run agrees with the reference up to a rigid transform that is
  // not the same everywhere: the map is bent by 0.3 m at x < 0.
  const Rigid2 east{4.0, -1.5, 0.7}, west{4.3, -1.5, 0.7};
  const std::vector<TimedPose> truth = Trajectory(63);  // once round
  std::vector<TimedPose> map;
  for (const TimedPose& p : truth)
    map.push_back(At(p.timestamp, (p.pose.x >= 0 ? east : west) * p.pose));
  const auto in_map = ToMapFrame(truth, map, 3);
  ASSERT_TRUE(in_map.ok()) << in_map.status();
  ASSERT_EQ(in_map->size(), truth.size());
  for (size_t i = 0; i < truth.size(); ++i) {
    if (std::abs(truth[i].pose.x) < 1.0) continue;  // where both are near
    const Rigid2 expected = (truth[i].pose.x >= 0 ? east : west) * truth[i].pose;
    EXPECT_NEAR((*in_map)[i].pose.x, expected.x, 1e-9) << i;
    EXPECT_NEAR((*in_map)[i].pose.y, expected.y, 1e-9) << i;
    EXPECT_NEAR((*in_map)[i].pose.theta, expected.theta, 1e-9) << i;
  }
}

TEST(ToMapFrameTest, RefusesRunsThatShareTooFewPoses) {
  const std::vector<TimedPose> truth = Trajectory(50);
  std::vector<TimedPose> map = Trajectory(5);
  EXPECT_FALSE(ToMapFrame(truth, map, 10).ok());
}

TEST(JudgeLocalizationTest, CountsCorrectWrongAndTheFirstFix) {
  const std::vector<TimedPose> truth = Trajectory(10);
  std::vector<LocalizationStep> steps;
  for (int i = 0; i < 10; ++i) {
    LocalizationStep s;
    s.timestamp_text = truth[i].timestamp_text;
    s.timestamp = truth[i].timestamp;
    s.pose = truth[i].pose;
    steps.push_back(s);
  }
  // 0-1 unknown, 2-3 ambiguous, 4-5 a confident wrong fix 15 m away,
  // 6 settling (0.7 m off), 7-9 correct.
  steps[2].hypotheses = steps[3].hypotheses = 2;
  for (int i = 4; i < 10; ++i) steps[i].localized = true;
  steps[4].pose.x += 15.0;
  steps[5].pose.theta += 0.5;
  steps[6].pose.y += 0.7;
  const LocalizationJudgement j = JudgeLocalization(steps, truth);
  EXPECT_EQ(j.scans, 10);
  EXPECT_EQ(j.judged, 10);
  EXPECT_EQ(j.localized, 6);
  EXPECT_EQ(j.ambiguous, 2);
  EXPECT_EQ(j.wrong, 2);
  EXPECT_EQ(j.longest_wrong_streak, 2);
  EXPECT_EQ(j.settling, 1);
  EXPECT_EQ(j.correct, 3);
  EXPECT_NEAR(j.time_to_correct_fix_s, 0.7, 1e-9);
  EXPECT_TRUE(j.wrong_before_first_fix);
  EXPECT_NEAR(j.max_error_m, 15.0, 1e-9);
  EXPECT_NEAR(j.mean_error_m, (15.0 + 0.7) / 6.0, 1e-9);
}

TEST(JudgeLocalizationTest, ScansWithoutAReferenceAreNotJudged) {
  const std::vector<TimedPose> truth = Trajectory(3);
  LocalizationStep s;
  s.timestamp_text = "99.000000";
  s.timestamp = 99.0;
  s.localized = true;
  const LocalizationJudgement j = JudgeLocalization({s}, truth);
  EXPECT_EQ(j.scans, 1);
  EXPECT_EQ(j.judged, 0);
  EXPECT_EQ(j.wrong, 0);
  EXPECT_LT(j.time_to_correct_fix_s, 0.0);
}

}  // namespace
}  // namespace seekmap::eval
