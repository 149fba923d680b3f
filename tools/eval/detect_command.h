// `seekmap-eval detect`: strongest hypothesis of an object per scene with the
// RFCH detector (core/vision) or a baseline; the contract of the output
// (HYPS.csv: image,object,x,y,score in pixels of the original scene) is
// relied on by tooling outside the repo. `seekmap-eval ko8` reuses
// RunDetection.
#ifndef SEEKMAP_TOOLS_EVAL_DETECT_COMMAND_H_
#define SEEKMAP_TOOLS_EVAL_DETECT_COMMAND_H_

#include <cstdio>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace seekmap::eval {

struct DetectObject {
  std::string name;
  std::string image;  // path
  std::string mask;   // path, 8-bit, non-zero = object
};

struct DetectScene {
  std::string image;  // as written in the list (reported back verbatim)
  std::string path;   // resolved path
  std::string object;
};

struct DetectResult {
  std::string image;
  std::string object;
  double x = 0;  // pixels of the original scene image
  double y = 0;
  double score = 0;
  double seconds = 0;  // detection time (decoding excluded)
};

// Every knob of the detection; defaults = `--method rfch` with the seed's
// options (Ekvall & Kragic: 6D, N 80, alpha 1.5, d_max 10, window 40/20,
// intersection, model descriptors on the black-background image).
struct DetectConfig {
  // Scenes are scaled to this width, training images by the same factor.
  int width = 320;
  // rfch | rfch+ | colorhist | backproject | sift | template.
  std::string method = "rfch";
  // Empty = the method's default (rfch: 6d, rfch+: see ApplyMethodDefaults).
  std::string descriptors;
  std::string similarity = "intersection";  // or chi2
  int clusters = 80;
  double alpha = 1.5;
  int d_max_px = 10;
  int window_px = 40;
  int step_px = 20;
  double window_object_fraction = 0;  // 0 = fixed window_px
  bool window_object_shape = false;   // window of the object box's shape
  int scene_ratio = 0;                // vision::SceneWeighting: 0 none, 1 ratio, 2 contrast
  bool black_background = true;
  // Training image scale factors relative to the scene factor (several =
  // one model per scale, the strongest over all).
  std::vector<double> train_scales = {1.0};
  int threads = 1;
  uint64_t seed = 0;
  // RFCH re-ranking by edge shape (vision/shape_score.h): the strongest
  // shape_candidates local maxima of the votes, each scored vote / best
  // vote + shape_weight x shape score (0 = off).
  double shape_weight = 0;
  int shape_candidates = 32;
  int shape_spread_px = 1;
};

// Applies the defaults of config->method to the fields the user did not
// set (`given` lists the option names given on the command line).
absl::Status ApplyMethodDefaults(const std::vector<std::string>& given, DetectConfig* config);

// CSV lists (header line first; paths absolute or relative to the CSV).
absl::StatusOr<std::vector<DetectObject>> ReadObjectsCsv(const std::string& path);
absl::StatusOr<std::vector<DetectScene>> ReadScenesCsv(const std::string& path);

// Runs the detector over all scenes; `progress` (may be null) gets a line
// per scene.
absl::StatusOr<std::vector<DetectResult>> RunDetection(const std::vector<DetectObject>& objects,
                                                       const std::vector<DetectScene>& scenes,
                                                       const DetectConfig& config,
                                                       std::FILE* progress);

// Writes HYPS.csv (image,object,x,y,score) through a temp file + rename.
absl::Status WriteHypotheses(const std::string& path, const std::vector<DetectResult>& results);

// Parses one detection option at argv[*i] (advancing *i past its value)
// into config; false if argv[*i] is not a detection option. Shared by
// detect and ko8. Errors (bad values) go to *error.
bool ParseDetectOption(int argc, char** argv, int* i, DetectConfig* config,
                       std::vector<std::string>* given, std::string* error);
std::string DetectOptionsUsage();

std::string DetectUsage();
// Runs `seekmap-eval detect ARGS...`; 0 ok, 1 failure, 2 usage.
int RunDetect(int argc, char** argv);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_DETECT_COMMAND_H_
