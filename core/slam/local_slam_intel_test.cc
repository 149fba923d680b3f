// Real data: LocalSlam over the first 2000 scans of intel.clf. Skips
// (loudly) when the data is absent. Data root: $SEEKMAP_DATA, else the
// compile definition SEEKMAP_DATA_DEFAULT; the log is
// <root>/slam/intel/intel.clf.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "core/sensors/carmen_parser.h"
#include "core/slam/local_slam.h"
#include "gtest/gtest.h"

namespace seekmap::slam {
namespace {

std::string IntelPath() {
  const char* env = std::getenv("SEEKMAP_DATA");
  const std::string root = env != nullptr && *env != '\0' ? env : SEEKMAP_DATA_DEFAULT;
  return root + "/slam/intel/intel.clf";
}

TEST(LocalSlamIntelTest, First2000ScansAreContinuousAndFast) {
  const std::string path = IntelPath();
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "\n*** SKIPPED: real data not found at %s (set SEEKMAP_DATA) ***\n\n",
                 path.c_str());
    GTEST_SKIP() << "SKIPPED: real data not found at " << path;
  }
  LocalSlam slam{LocalSlamOptions{}};
  std::string line;
  int line_number = 0, num_scans = 0;
  double slam_seconds = 0.0, first_t = 0.0, last_t = 0.0;
  Rigid2 last_pose, last_odometry;
  double max_jump_m = 0.0, max_jump_rad = 0.0, sum_score = 0.0;
  while (num_scans < 2000 && std::getline(in, line)) {
    ++line_number;
    auto parsed = sensors::ParseCarmenLine(line);
    ASSERT_TRUE(parsed.ok()) << path << ":" << line_number << ": " << parsed.status();
    if (!parsed->has_value()) continue;
    const auto* scan = std::get_if<sensors::LaserScan>(&**parsed);
    if (scan == nullptr) continue;  // FLASER carries its own odometry.
    const auto start = std::chrono::steady_clock::now();
    const absl::StatusOr<LocalSlamResult> result = slam.AddScan(*scan);
    slam_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(result.ok()) << result.status();
    const Rigid2 odometry{scan->robot_pose.x, scan->robot_pose.y, scan->robot_pose.theta};
    if (num_scans == 0) {
      first_t = scan->timestamp_s;
    } else {
      // Continuity: the matched increment stays close to the odometry one.
      const Rigid2 matched = Between(last_pose, result->local_pose);
      const Rigid2 odom = Between(last_odometry, odometry);
      max_jump_m = std::max(max_jump_m, std::hypot(matched.x - odom.x, matched.y - odom.y));
      max_jump_rad = std::max(max_jump_rad, std::abs(NormalizeAngle(matched.theta - odom.theta)));
      sum_score += result->match_score;
    }
    last_t = scan->timestamp_s;
    last_pose = result->local_pose;
    last_odometry = odometry;
    ++num_scans;
  }
  ASSERT_EQ(num_scans, 2000);
  const double ms_per_scan = 1e3 * slam_seconds / num_scans;
  std::printf(
      "intel first %d scans (%.0f s of log): %.3f ms/scan, %.0fx real time, "
      "max increment deviation from odometry %.3f m / %.2f deg, mean score %.3f, "
      "%d nodes, %d submaps\n",
      num_scans, last_t - first_t, ms_per_scan, (last_t - first_t) / slam_seconds, max_jump_m,
      max_jump_rad * 180.0 / M_PI, sum_score / (num_scans - 1), slam.num_nodes(),
      slam.submaps().num_submaps());
  EXPECT_LT(max_jump_m, 0.3);
  EXPECT_LT(max_jump_rad, 20.0 * M_PI / 180.0);
  EXPECT_GT(sum_score / (num_scans - 1), 0.6);
  EXPECT_GT(slam.num_nodes(), 100);
  EXPECT_GT(slam.submaps().num_submaps(), 2);
#ifdef NDEBUG
  // Optimized builds only (sanitizer/debug builds are far slower): 15x
  // real time is 13 ms per 5 Hz scan; demand a 5x margin over that.
  EXPECT_LT(ms_per_scan, 13.0 / 5.0);
#endif
}

}  // namespace
}  // namespace seekmap::slam
