// `seekmap-eval ko8`: the RFCH detector (or a baseline) on the CMU Kitchen
// Occlusion single-object set (datasets.md section 1), plain or mosaic
// protocol; prints the detection rate per object and overall.
#ifndef SEEKMAP_TOOLS_EVAL_KO8_COMMAND_H_
#define SEEKMAP_TOOLS_EVAL_KO8_COMMAND_H_

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "tools/eval/detect_command.h"

namespace seekmap::eval {

// Box of the labelled object: centre and size, pixels of the scene.
struct Ko8Box {
  double cx = 0, cy = 0, w = 0, h = 0;
  bool Contains(double x, double y) const {
    return std::abs(x - cx) <= w / 2 && std::abs(y - cy) <= h / 2;
  }
};

// Parses a .bbox file body: "cx cy w h", blanks or commas, plain or
// scientific notation. InvalidArgument otherwise.
absl::StatusOr<Ko8Box> ParseKo8Box(const std::string& text);

struct Ko8Options {
  std::string data_dir;            // .../ko8_single
  std::string protocol = "plain";  // or mosaic
  uint64_t seed = 0;               // mosaic layout
  int max_scenes_per_object = 0;   // 0 = all 100
  DetectConfig detect;
};

struct Ko8ObjectRate {
  std::string name;
  int scenes = 0;
  int hits = 0;
};

struct Ko8Report {
  std::vector<Ko8ObjectRate> objects;
  int scenes = 0;
  int hits = 0;
  double seconds_per_scene = 0;
  double Rate() const { return scenes > 0 ? static_cast<double>(hits) / scenes : 0.0; }
};

// Builds the lists (and for mosaic the mosaics, in a temp dir removed
// afterwards), runs RunDetection and scores. `results` (may be null) gets
// the hypotheses.
absl::StatusOr<Ko8Report> RunKo8(const Ko8Options& options, std::FILE* progress,
                                 std::vector<DetectResult>* results);

std::string Ko8Usage();
int RunKo8Command(int argc, char** argv);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_KO8_COMMAND_H_
