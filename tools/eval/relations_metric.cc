#include "tools/eval/relations_metric.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <system_error>
#include <unordered_map>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/common/text_fields.h"

namespace seekmap::eval {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// Calls `handle(fields, values, line_number)` for each non-blank,
// non-comment line with exactly `num_fields` numbers; stops at the first
// error (returned, prefixed with FILE:LINE).
template <typename Handler>
absl::Status ForEachLine(std::string_view text, std::string_view file_name, size_t num_fields,
                         const char* format, Handler handle) {
  int line_number = 0;
  size_t pos = 0;
  std::vector<double> values(num_fields);
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::vector<std::string_view> fields = SplitWhitespaceFields(line);
    if (fields.empty() || fields[0].front() == '#') continue;
    auto error = [&](const std::string& what) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s:%d: %s (expected `%s`)", std::string(file_name), line_number, what, format));
    };
    if (fields.size() != num_fields) {
      return error(absl::StrFormat("%d fields, not %d", fields.size(), num_fields));
    }
    for (size_t k = 0; k < num_fields; ++k) {
      if (!ParseFiniteDouble(fields[k], &values[k])) {
        return error(
            absl::StrFormat("field %d '%s' is not a finite number", k + 1, std::string(fields[k])));
      }
    }
    absl::Status status = handle(fields, values, line_number);
    if (!status.ok()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s:%d: %s", std::string(file_name), line_number, status.message()));
    }
  }
  return absl::OkStatus();
}

ErrorStats ComputeStats(const std::vector<double>& values) {
  ErrorStats stats;
  if (values.empty()) return stats;
  double sum = 0.0;
  for (double v : values) {
    sum += v;
    stats.max = std::max(stats.max, v);
  }
  stats.mean = sum / values.size();
  double squares = 0.0;
  for (double v : values) squares += (v - stats.mean) * (v - stats.mean);
  stats.std = std::sqrt(squares / values.size());
  return stats;
}

// Timestamp lookup: exact text, then nearest numeric value within the
// tolerance.
class PoseIndex {
 public:
  PoseIndex(const std::vector<TimedPose>& poses, double tolerance_seconds)
      : tolerance_(tolerance_seconds) {
    by_text_.reserve(poses.size());
    by_value_.reserve(poses.size());
    for (size_t i = 0; i < poses.size(); ++i) {
      by_text_.emplace(poses[i].timestamp_text, i);
      by_value_.emplace_back(poses[i].timestamp, i);
    }
    std::sort(by_value_.begin(), by_value_.end());
  }

  // The index of the pose, or -1; `exact` tells how it was matched.
  int Find(const std::string& text, double value, bool* exact) const {
    if (auto it = by_text_.find(text); it != by_text_.end()) {
      *exact = true;
      return static_cast<int>(it->second);
    }
    *exact = false;
    auto it =
        std::lower_bound(by_value_.begin(), by_value_.end(), std::pair<double, size_t>{value, 0});
    int best = -1;
    double best_distance = tolerance_;
    for (auto candidate : {it, it == by_value_.begin() ? it : it - 1}) {
      if (candidate == by_value_.end()) continue;
      const double distance = std::abs(candidate->first - value);
      if (distance <= best_distance) {
        best_distance = distance;
        best = static_cast<int>(candidate->second);
      }
    }
    return best;
  }

 private:
  double tolerance_;
  std::unordered_map<std::string, size_t> by_text_;
  std::vector<std::pair<double, size_t>> by_value_;
};

}  // namespace

absl::StatusOr<std::vector<Relation>> ParseRelations(std::string_view text,
                                                     std::string_view file_name) {
  std::vector<Relation> relations;
  absl::Status status = ForEachLine(
      text, file_name, 8, "t1 t2 x y z roll pitch yaw",
      [&](const std::vector<std::string_view>& fields, const std::vector<double>& v, int line) {
        Relation r;
        r.t1_text = std::string(fields[0]);
        r.t2_text = std::string(fields[1]);
        r.t1 = v[0];
        r.t2 = v[1];
        r.motion = Rigid2{v[2], v[3], v[7]};
        r.line = line;
        relations.push_back(std::move(r));
        return absl::OkStatus();
      });
  if (!status.ok()) return status;
  return relations;
}

absl::StatusOr<std::vector<TimedPose>> ParsePoses(std::string_view text,
                                                  std::string_view file_name) {
  std::vector<TimedPose> poses;
  std::unordered_map<std::string, int> line_of;
  absl::Status status =
      ForEachLine(text, file_name, 4, "timestamp x y theta",
                  [&](const std::vector<std::string_view>& fields, const std::vector<double>& v,
                      int line) -> absl::Status {
                    TimedPose p;
                    p.timestamp_text = std::string(fields[0]);
                    const auto [it, inserted] = line_of.emplace(p.timestamp_text, line);
                    if (!inserted) {
                      return absl::InvalidArgumentError(absl::StrFormat(
                          "timestamp %s already on line %d", p.timestamp_text, it->second));
                    }
                    p.timestamp = v[0];
                    p.pose = Rigid2{v[1], v[2], v[3]};
                    p.line = line;
                    poses.push_back(std::move(p));
                    return absl::OkStatus();
                  });
  if (!status.ok()) return status;
  return poses;
}

absl::StatusOr<RelationsResult> EvaluateRelations(const std::vector<Relation>& relations,
                                                  const std::vector<TimedPose>& poses,
                                                  const RelationsOptions& options) {
  RelationsResult result;
  result.num_relations = static_cast<int>(relations.size());
  const PoseIndex index(poses, options.timestamp_tolerance_seconds);
  std::vector<double> translational, rotational, translational2, rotational2;
  for (const Relation& r : relations) {
    bool exact1 = false, exact2 = false;
    const int i1 = index.Find(r.t1_text, r.t1, &exact1);
    const int i2 = index.Find(r.t2_text, r.t2, &exact2);
    if (i1 < 0 || i2 < 0) {
      result.missing.push_back({r.line, r.t1_text, r.t2_text, i1 < 0, i2 < 0});
      continue;
    }
    result.num_exact_matches += (exact1 ? 1 : 0) + (exact2 ? 1 : 0);
    result.num_tolerance_matches += (exact1 ? 0 : 1) + (exact2 ? 0 : 1);
    const Rigid2 delta = Between(poses[i1].pose, poses[i2].pose);
    // |t(delta) - t(relation)| equals the translation norm of
    // inv(relation) * delta (rotations preserve length).
    const double t = std::hypot(delta.x - r.motion.x, delta.y - r.motion.y);
    const double a = std::abs(NormalizeAngle(delta.theta - r.motion.theta)) * kRadToDeg;
    translational.push_back(t);
    translational2.push_back(t * t);
    rotational.push_back(a);
    rotational2.push_back(a * a);
  }
  result.num_used = static_cast<int>(translational.size());
  if (!result.missing.empty() && !options.allow_missing) {
    const MissingRelation& m = result.missing.front();
    return absl::InvalidArgumentError(
        absl::StrFormat("%d of %d relations have a timestamp with no pose (first: line %d, %s %s); "
                        "use --allow-missing to skip them",
                        result.missing.size(), relations.size(), m.line,
                        m.t1_missing ? m.t1_text + " missing" : m.t1_text,
                        m.t2_missing ? m.t2_text + " missing" : m.t2_text));
  }
  if (result.num_used == 0) {
    return absl::InvalidArgumentError("no relation could be evaluated");
  }
  result.translational_m = ComputeStats(translational);
  result.translational_m2 = ComputeStats(translational2);
  result.rotational_deg = ComputeStats(rotational);
  result.rotational_deg2 = ComputeStats(rotational2);
  return result;
}

std::string FormatRelationsReport(const RelationsResult& r) {
  std::string out =
      absl::StrFormat("relations used: %d of %d (timestamps matched: %d exact text, %d by value)\n",
                      r.num_used, r.num_relations, r.num_exact_matches, r.num_tolerance_matches);
  if (!r.missing.empty()) {
    out += absl::StrFormat("relations skipped (timestamp without pose): %d\n", r.missing.size());
    for (const MissingRelation& m : r.missing) {
      out += absl::StrFormat("  line %d: %s%s %s%s\n", m.line, m.t1_text,
                             m.t1_missing ? " (missing)" : "", m.t2_text,
                             m.t2_missing ? " (missing)" : "");
    }
  }
  auto row = [](const char* name, const ErrorStats& s) {
    return absl::StrFormat("%-28s mean %10.6f  std %10.6f  max %10.6f\n", name, s.mean, s.std,
                           s.max);
  };
  out += row("translational error [m]", r.translational_m);
  out += row("translational error^2 [m^2]", r.translational_m2);
  out += row("rotational error [deg]", r.rotational_deg);
  out += row("rotational error^2 [deg^2]", r.rotational_deg2);
  return out;
}

}  // namespace seekmap::eval
