#include "tools/eval/relations_command.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_format.h"
#include "tools/eval/relations_metric.h"

namespace seekmap::eval {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

absl::StatusOr<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return absl::NotFoundError(absl::StrFormat("%s: cannot open: %s", path, std::strerror(errno)));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return absl::DataLossError(absl::StrFormat("%s: read error", path));
  return text.str();
}

int UsageError(const std::string& message) {
  std::fprintf(stderr, "seekmap-eval relations: %s\n\n%s", message.c_str(),
               RelationsUsage().c_str());
  return kExitUsage;
}

}  // namespace

std::string RelationsUsage() {
  return "usage: seekmap-eval relations --poses POSES --relations RELATIONS [--allow-missing]\n"
         "                              [--timestamp-tolerance SECONDS]\n"
         "\n"
         "The relations metric of Kuemmerle et al. 2009 (\"On measuring the accuracy of SLAM\n"
         "algorithms\"): for every relation, delta = inv(P(t1)) * P(t2) of the estimated poses\n"
         "against the true relative motion; translational error [m] and rotational error [deg],\n"
         "mean, std and max, absolute and squared.\n"
         "\n"
         "  --poses POSES          estimated robot poses, lines `timestamp x y theta`\n"
         "                         (seconds, metres, radians; '#' comments)\n"
         "  --relations RELATIONS  lines `t1 t2 x y z roll pitch yaw` (z, roll, pitch ignored)\n"
         "  --allow-missing        skip (and list) relations whose timestamps have no pose;\n"
         "                         without it any such relation is an error\n"
         "  --timestamp-tolerance SECONDS\n"
         "                         timestamps are matched by exact text first, then to the\n"
         "                         nearest pose timestamp within this (default 1e-4)\n"
         "\n"
         "Exit status: 0 computed; 1 unreadable/malformed file or missing timestamps; 2 usage.\n";
}

int RunRelations(int argc, char** argv) {
  std::string poses_path, relations_path;
  RelationsOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) return false;
      *out = argv[++i];
      return true;
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(RelationsUsage().c_str(), stdout);
      return kExitOk;
    } else if (arg == "--poses") {
      if (!value(&poses_path)) return UsageError("--poses needs a file");
    } else if (arg == "--relations") {
      if (!value(&relations_path)) return UsageError("--relations needs a file");
    } else if (arg == "--allow-missing") {
      options.allow_missing = true;
    } else if (arg == "--timestamp-tolerance") {
      std::string text;
      if (!value(&text)) return UsageError("--timestamp-tolerance needs seconds");
      double seconds = 0.0;
      const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), seconds);
      if (ec != std::errc() || ptr != text.data() + text.size() || !(seconds >= 0.0) ||
          !std::isfinite(seconds)) {
        return UsageError("--timestamp-tolerance: '" + text + "' is not a number >= 0");
      }
      options.timestamp_tolerance_seconds = seconds;
    } else {
      return UsageError("unknown argument '" + std::string(arg) + "'");
    }
  }
  if (poses_path.empty()) return UsageError("--poses is required");
  if (relations_path.empty()) return UsageError("--relations is required");

  auto fail = [](const absl::Status& status) {
    std::fprintf(stderr, "seekmap-eval relations: %s\n", std::string(status.message()).c_str());
    return kExitFailure;
  };
  absl::StatusOr<std::string> poses_text = ReadFile(poses_path);
  if (!poses_text.ok()) return fail(poses_text.status());
  absl::StatusOr<std::string> relations_text = ReadFile(relations_path);
  if (!relations_text.ok()) return fail(relations_text.status());
  absl::StatusOr<std::vector<TimedPose>> poses = ParsePoses(*poses_text, poses_path);
  if (!poses.ok()) return fail(poses.status());
  absl::StatusOr<std::vector<Relation>> relations = ParseRelations(*relations_text, relations_path);
  if (!relations.ok()) return fail(relations.status());
  absl::StatusOr<RelationsResult> result = EvaluateRelations(*relations, *poses, options);
  if (!result.ok()) return fail(result.status());
  std::fputs(FormatRelationsReport(*result).c_str(), stdout);
  return kExitOk;
}

}  // namespace seekmap::eval
