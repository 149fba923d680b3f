// The relations metric of R. Kuemmerle, B. Steder, C. Dornhege, M. Ruhnke,
// G. Grisetti, C. Stachniss, A. Kleiner, "On measuring the accuracy of SLAM
// algorithms", Autonomous Robots 27(4), 2009, sec. 3 (eq. 2): for every
// ground-truth relation (t1, t2, true motion), the estimated motion
// delta = inv(P(t1)) * P(t2) is compared with the true one; translational
// error = |t(delta) - t(relation)| in metres, rotational error = |wrapped
// yaw(delta) - yaw(relation)| in degrees (the 2D projection used by the
// published tables, e.g. Hess et al. ICRA 2016 Table II).
//
// Pure functions over file *text*: reading the files is the caller's job.
#ifndef SEEKMAP_TOOLS_EVAL_RELATIONS_METRIC_H_
#define SEEKMAP_TOOLS_EVAL_RELATIONS_METRIC_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/rigid2.h"

namespace seekmap::eval {

// One line `t1 t2 x y z roll pitch yaw` of a relations file. z, roll and
// pitch are read and ignored (planar data sets).
struct Relation {
  std::string t1_text;  // The timestamp tokens as written.
  std::string t2_text;
  double t1 = 0.0;  // Seconds.
  double t2 = 0.0;
  Rigid2 motion;  // True inv(X(t1)) * X(t2): x, y metres, yaw radians.
  int line = 0;   // 1-based line number in the file.
};

// One line `timestamp x y theta` of a poses file (the estimated robot pose
// at the laser scan taken at `timestamp`).
struct TimedPose {
  std::string timestamp_text;
  double timestamp = 0.0;  // Seconds.
  Rigid2 pose;             // Metres, radians.
  int line = 0;
};

// Both parsers skip blank lines and lines starting with '#'. Any other line
// must have exactly 8 (relations) or 4 (poses) finite numbers separated by
// spaces or tabs; otherwise InvalidArgument "FILE:LINE: what was wrong".
// `file_name` is only used in messages.
absl::StatusOr<std::vector<Relation>> ParseRelations(std::string_view text,
                                                     std::string_view file_name);
// Also rejects two poses with the same timestamp text.
absl::StatusOr<std::vector<TimedPose>> ParsePoses(std::string_view text,
                                                  std::string_view file_name);

struct RelationsOptions {
  // A relation timestamp is matched to a pose by exact text first; when no
  // pose has that exact text (e.g. "90.2396" vs "90.239599"), to the pose
  // whose numeric timestamp is nearest, if within this tolerance. Default
  // 1e-4 s: well below the 13-75 ms between laser scans of the benchmark
  // logs, and above the 1e-6 s printing resolution of CARMEN logs.
  double timestamp_tolerance_seconds = 1e-4;
  // When false (default), a relation with a timestamp that matches no pose
  // makes EvaluateRelations fail; when true such relations are skipped and
  // listed in RelationsResult::missing.
  bool allow_missing = false;
};

// mean, population standard deviation and maximum of a set of values.
struct ErrorStats {
  double mean = 0.0;
  double std = 0.0;
  double max = 0.0;
};

struct MissingRelation {
  int line = 0;  // Line in the relations file.
  std::string t1_text;
  std::string t2_text;
  bool t1_missing = false;
  bool t2_missing = false;
};

struct RelationsResult {
  int num_relations = 0;  // In the relations file.
  int num_used = 0;       // Both timestamps matched.
  // Relation endpoints (2 per used relation) matched by exact text vs. by
  // numeric tolerance.
  int num_exact_matches = 0;
  int num_tolerance_matches = 0;
  std::vector<MissingRelation> missing;
  ErrorStats translational_m;   // Metres.
  ErrorStats translational_m2;  // Squared translational error, m^2.
  ErrorStats rotational_deg;    // Degrees.
  ErrorStats rotational_deg2;   // Squared rotational error, deg^2.
};

// Evaluates `poses` against `relations`. Fails with InvalidArgument when
// relations are missing (unless options.allow_missing; the message names the
// first missing line), or when no relation could be used.
absl::StatusOr<RelationsResult> EvaluateRelations(const std::vector<Relation>& relations,
                                                  const std::vector<TimedPose>& poses,
                                                  const RelationsOptions& options = {});

// The human-readable table printed by `seekmap-eval relations`.
std::string FormatRelationsReport(const RelationsResult& result);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_RELATIONS_METRIC_H_
