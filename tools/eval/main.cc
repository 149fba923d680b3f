// seekmap-eval: offline evaluation and benchmark tool of seekmap. Each
// subcommand lives in its own file as `int RunXxx(int argc, char** argv)`;
// this file only dispatches by name. Run `seekmap-eval --help`.
#include <array>
#include <cstdio>
#include <string_view>

#include "core/common/heap_policy.h"
#include "tools/eval/detect_command.h"
#include "tools/eval/ko8_command.h"
#include "tools/eval/load_command.h"
#include "tools/eval/localize_command.h"
#include "tools/eval/relations_command.h"
#include "tools/eval/rooms_command.h"
#include "tools/eval/rooms_score_command.h"
#include "tools/eval/search_command.h"
#include "tools/eval/slam_command.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;

struct Subcommand {
  std::string_view name;
  // One line for the overview.
  std::string_view summary;
  // Receives the arguments from the subcommand's name on: argv[0] is the
  // name, argv[argc] is nullptr. Returns the process exit code.
  int (*run)(int argc, char** argv);
};

// One entry per subcommand, alphabetical.
constexpr auto kSubcommands = std::to_array<Subcommand>({
    {"detect", "strongest hypothesis per scene (RFCH object detector or a baseline)",
     seekmap::eval::RunDetect},
    {"ko8", "object detection rate on CMU KO8 (plain or mosaic protocol)",
     seekmap::eval::RunKo8Command},
    {"load", "gRPC load test of seekmapd; reports RPC latency and real-time loop misses",
     seekmap::eval::RunLoad},
    {"localize", "localisation in a saved map over a CARMEN log (tracking, global search)",
     seekmap::eval::RunLocalize},
    {"relations", "Kuemmerle et al. 2009 relations metric of estimated poses",
     seekmap::eval::RunRelations},
    {"search", "the object search in the simulator: detections, false positives, errors, times",
     seekmap::eval::RunSearch},
    {"slam", "graph SLAM over a CARMEN log; writes the pose of every scan", seekmap::eval::RunSlam},
    {"rooms", "rooms by the navigation-graph method on a floor plan toured by the simulator",
     seekmap::eval::RunRooms},
    {"rooms-score", "precision/recall of a room segmentation against ground truth (Bormann 2016)",
     seekmap::eval::RunRoomsScore},
});

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: seekmap-eval SUBCOMMAND [OPTIONS]\n"
               "       seekmap-eval SUBCOMMAND --help\n"
               "\n"
               "Offline evaluation and benchmarks for seekmap.\n"
               "\n"
               "Subcommands:\n");
  for (const Subcommand& s : kSubcommands) {
    std::fprintf(out, "  %-12.*s %.*s\n", static_cast<int>(s.name.size()), s.name.data(),
                 static_cast<int>(s.summary.size()), s.summary.data());
  }
  std::fprintf(out,
               "\n"
               "Exit status: 0 success, 1 the evaluation ran but failed (errors, unmet\n"
               "thresholds), 2 usage error.\n");
}

}  // namespace

int main(int argc, char** argv) {
  // As seekmapd: freed buffers stay in the heap (core/common/heap_policy.h),
  // so the evaluations time what the daemon does.
  seekmap::KeepFreedMemory();
  if (argc < 2) {
    std::fprintf(stderr, "seekmap-eval: missing subcommand\n");
    PrintUsage(stderr);
    return kExitUsage;
  }
  const std::string_view name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    PrintUsage(stdout);
    return kExitOk;
  }
  for (const Subcommand& s : kSubcommands) {
    if (s.name == name) return s.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "seekmap-eval: unknown subcommand '%s'\n", argv[1]);
  PrintUsage(stderr);
  return kExitUsage;
}
