#include "tools/eval/localization_judge.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <unordered_map>

#include "absl/strings/str_format.h"

namespace seekmap::eval {
namespace {

constexpr double kTimestampTolerance = 1e-4;

// Reference lookup by timestamp: exact text first, else nearest in time.
class PoseIndex {
 public:
  explicit PoseIndex(const std::vector<TimedPose>& poses) {
    for (const TimedPose& p : poses) {
      by_text_.emplace(p.timestamp_text, p.pose);
      by_time_.emplace(p.timestamp, p.pose);
    }
  }
  std::optional<Rigid2> Find(const std::string& text, double t) const {
    if (auto it = by_text_.find(text); it != by_text_.end()) return it->second;
    auto it = by_time_.lower_bound(t - kTimestampTolerance);
    std::optional<Rigid2> best;
    double best_dt = kTimestampTolerance;
    for (; it != by_time_.end() && it->first <= t + kTimestampTolerance; ++it) {
      const double dt = std::abs(it->first - t);
      if (dt <= best_dt) {
        best_dt = dt;
        best = it->second;
      }
    }
    return best;
  }

 private:
  std::unordered_map<std::string, Rigid2> by_text_;
  std::multimap<double, Rigid2> by_time_;
};

}  // namespace

absl::StatusOr<std::vector<TimedPose>> ToMapFrame(const std::vector<TimedPose>& truth,
                                                  const std::vector<TimedPose>& map_poses,
                                                  int neighbours) {
  const PoseIndex index(truth);
  // T_i = map_i * inv(truth_i) for every shared timestamp, keyed by the
  // truth position; thinned to one pair per 0.1 m of travel.
  std::vector<std::pair<Eigen::Vector2d, Rigid2>> pairs;
  for (const TimedPose& p : map_poses) {
    const std::optional<Rigid2> f = index.Find(p.timestamp_text, p.timestamp);
    if (!f.has_value()) continue;
    if (!pairs.empty() && (pairs.back().first - f->translation()).norm() < 0.1) continue;
    pairs.emplace_back(f->translation(), p.pose * f->Inverse());
  }
  if (static_cast<int>(pairs.size()) < std::max(neighbours, 1)) {
    return absl::InvalidArgumentError(absl::StrFormat("only %d poses share a timestamp (need %d)",
                                                      pairs.size(), std::max(neighbours, 1)));
  }
  std::vector<TimedPose> out;
  out.reserve(truth.size());
  std::vector<std::pair<double, int>> by_distance(pairs.size());
  for (const TimedPose& t : truth) {
    for (size_t i = 0; i < pairs.size(); ++i) {
      by_distance[i] = {(pairs[i].first - t.pose.translation()).squaredNorm(), static_cast<int>(i)};
    }
    std::nth_element(by_distance.begin(), by_distance.begin() + (neighbours - 1),
                     by_distance.end());
    // The mean of nearly equal transforms: translations and headings
    // (circular) averaged.
    double x = 0, y = 0, c = 0, s = 0;
    for (int k = 0; k < neighbours; ++k) {
      const Rigid2& T = pairs[by_distance[k].second].second;
      x += T.x;
      y += T.y;
      c += std::cos(T.theta);
      s += std::sin(T.theta);
    }
    const Rigid2 mean{x / neighbours, y / neighbours, std::atan2(s, c)};
    TimedPose p = t;
    p.pose = mean * t.pose;
    out.push_back(std::move(p));
  }
  return out;
}

LocalizationJudgement JudgeLocalization(const std::vector<LocalizationStep>& steps,
                                        const std::vector<TimedPose>& truth_in_map,
                                        const LocalizationJudgeOptions& options) {
  const PoseIndex index(truth_in_map);
  LocalizationJudgement j;
  int streak = 0;
  double error_sum = 0.0;
  const double t0 = steps.empty() ? 0.0 : steps.front().timestamp;
  for (const LocalizationStep& step : steps) {
    ++j.scans;
    if (step.hypotheses > 1) ++j.ambiguous;
    if (step.localized) ++j.localized;
    const std::optional<Rigid2> truth = index.Find(step.timestamp_text, step.timestamp);
    if (!truth.has_value()) continue;
    ++j.judged;
    if (!step.localized) {
      streak = 0;
      continue;
    }
    const double d = std::hypot(step.pose.x - truth->x, step.pose.y - truth->y);
    const double a = std::abs(NormalizeAngle(step.pose.theta - truth->theta));
    error_sum += d;
    j.max_error_m = std::max(j.max_error_m, d);
    if (d < options.correct_m && a < options.correct_rad) {
      ++j.correct;
      if (j.time_to_correct_fix_s < 0) j.time_to_correct_fix_s = step.timestamp - t0;
      streak = 0;
    } else if (d > options.wrong_m || a > options.wrong_rad) {
      ++j.wrong;
      if (j.time_to_correct_fix_s < 0) j.wrong_before_first_fix = true;
      j.longest_wrong_streak = std::max(j.longest_wrong_streak, ++streak);
    } else {
      ++j.settling;
      streak = 0;
    }
  }
  const int localized_judged = j.correct + j.wrong + j.settling;
  j.mean_error_m = localized_judged > 0 ? error_sum / localized_judged : 0.0;
  return j;
}

std::string FormatLocalizationErrors(const std::vector<LocalizationStep>& steps,
                                     const std::vector<TimedPose>& truth_in_map) {
  const PoseIndex index(truth_in_map);
  std::string out = "# timestamp localised hypotheses error_m error_deg\n";
  for (const LocalizationStep& step : steps) {
    const std::optional<Rigid2> truth = index.Find(step.timestamp_text, step.timestamp);
    const double d = truth ? std::hypot(step.pose.x - truth->x, step.pose.y - truth->y) : -1.0;
    const double a =
        truth ? std::abs(NormalizeAngle(step.pose.theta - truth->theta)) * 180.0 / M_PI : -1.0;
    out += absl::StrFormat("%s %d %d %.3f %.2f\n", step.timestamp_text, step.localized ? 1 : 0,
                           step.hypotheses, d, a);
  }
  return out;
}

std::string FormatLocalizationJudgement(const LocalizationJudgement& j) {
  std::string out = absl::StrFormat(
      "against the reference: %d of %d scans judged; %d localised: %d correct (< 0.5 m, 5 deg), "
      "%d wrong (> 1 m or 10 deg; longest run %d scans); %d scans ambiguous\n",
      j.judged, j.scans, j.localized, j.correct, j.wrong, j.longest_wrong_streak, j.ambiguous);
  if (j.time_to_correct_fix_s >= 0) {
    out += absl::StrFormat("first correct fix %.1f s after the start%s\n", j.time_to_correct_fix_s,
                           j.wrong_before_first_fix ? " (a wrong fix came first)" : "");
  } else {
    out += "no correct fix\n";
  }
  out += absl::StrFormat("localised position error: mean %.3f m, max %.3f m\n", j.mean_error_m,
                         j.max_error_m);
  return out;
}

}  // namespace seekmap::eval
