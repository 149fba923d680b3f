// Judges a localisation run against reference poses: which scans the
// localiser reported as localised, and whether those poses were right.
//
// The reference comes from SLAM over the whole log (`truth`, its own map
// frame); the localiser ran in a map built from part of the log, whose
// frame differs. The difference is estimated from the poses both SLAM runs
// share (`map_poses`: the map's own trajectory), so no ground truth beyond
// the logs is needed.
//
// Pure functions: reading the files is the caller's job.
#ifndef SEEKMAP_TOOLS_EVAL_LOCALIZATION_JUDGE_H_
#define SEEKMAP_TOOLS_EVAL_LOCALIZATION_JUDGE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/rigid2.h"
#include "tools/eval/relations_metric.h"

namespace seekmap::eval {

// `truth` in the frame of `map_poses`, place by place: two SLAM runs of the
// same building agree locally but may bend against each other by tenths of
// a metre across it, so each truth pose is taken by the mean transform of
// the `neighbours` shared-timestamp pairs nearest to it (nearest by truth
// position), not by one transform for the whole map. InvalidArgument when
// fewer than `neighbours` timestamps match.
absl::StatusOr<std::vector<TimedPose>> ToMapFrame(const std::vector<TimedPose>& truth,
                                                  const std::vector<TimedPose>& map_poses,
                                                  int neighbours = 10);

// One scan of the localisation run.
struct LocalizationStep {
  std::string timestamp_text;
  double timestamp = 0.0;
  bool localized = false;
  int hypotheses = 0;
  Rigid2 pose;  // map frame
};

struct LocalizationJudgeOptions {
  // A localised pose is correct within these, wrong beyond either of the
  // wrong_* limits (in between: neither, e.g. a pose settling).
  double correct_m = 0.5;
  double correct_rad = 5.0 * M_PI / 180.0;
  double wrong_m = 1.0;
  double wrong_rad = 10.0 * M_PI / 180.0;
};

struct LocalizationJudgement {
  int scans = 0;
  int judged = 0;  // scans with a reference pose
  int localized = 0;
  int ambiguous = 0;  // more than one hypothesis
  int correct = 0;    // localised and correct
  int wrong = 0;      // localised and wrong: a wrong fix reported as certain
  int settling = 0;   // localised, neither correct nor wrong
  int longest_wrong_streak = 0;
  // Log seconds from the first scan to the first localised, correct scan
  // (-1: never), and whether a wrong localised scan came before it.
  double time_to_correct_fix_s = -1.0;
  bool wrong_before_first_fix = false;
  // Localised scans' position error (metres): mean and maximum.
  double mean_error_m = 0.0;
  double max_error_m = 0.0;
};

// `truth_in_map` are the reference poses already in the map frame.
LocalizationJudgement JudgeLocalization(const std::vector<LocalizationStep>& steps,
                                        const std::vector<TimedPose>& truth_in_map,
                                        const LocalizationJudgeOptions& options = {});

std::string FormatLocalizationJudgement(const LocalizationJudgement& j);

// One line per scan: "timestamp localised hypotheses error_m error_deg"
// (errors -1 without a reference pose), for plots and for finding the
// wrong stretches.
std::string FormatLocalizationErrors(const std::vector<LocalizationStep>& steps,
                                     const std::vector<TimedPose>& truth_in_map);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_LOCALIZATION_JUDGE_H_
