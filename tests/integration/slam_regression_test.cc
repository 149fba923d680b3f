// Short SLAM regression on real data: seekmap-eval slam over the first
// part of the Intel lab log (the same path as the daemon's mapping loop),
// scored with seekmap-eval relations on the relations inside that part.
// The bounds are regression guards set from measured runs (see the test
// body), not the accuracy targets; the full evaluation is
// `seekmap-eval slam` + `relations` on the whole log (README).
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/daemon_process.h"

namespace seekmap {
namespace {

// The number after "mean" on the report line that starts with `label`, or
// -1. (No std::regex: GCC 12 warns inside it under the sanitizer build.)
double MeanAfter(const std::string& report, const std::string& label) {
  std::istringstream lines(report);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind(label, 0) != 0) continue;
    std::istringstream words(line.substr(label.size()));
    std::string word;
    while (words >> word) {
      if (word == "mean" && words >> word) return std::stod(word);
    }
  }
  return -1.0;
}

TEST(SlamRegressionTest, IntelPrefixAccuracyAndPoseCount) {
  const std::string data = testing::DataDir() + "/slam/intel";
  if (!std::filesystem::exists(data + "/intel.clf")) {
    GTEST_SKIP() << "SKIPPED: real data not found at " << data << " (set SEEKMAP_DATA)";
  }
  const std::string dir = testing::MakeTempDir("slam_regression");
  // The first 4000 laser scans (about 800 s of the 2691 s log) plus the
  // odometry between them.
  const std::string prefix = dir + "/intel_prefix.clf";
  {
    std::ifstream in(data + "/intel.clf");
    std::ofstream out(prefix);
    std::string line;
    int scans = 0;
    while (std::getline(in, line) && scans < 4000) {
      if (line.rfind("FLASER", 0) == 0) ++scans;
      out << line << "\n";
    }
    ASSERT_EQ(scans, 4000);
  }
  const std::string poses = dir + "/poses.txt";
  const std::string state = dir + "/intel_prefix.state";
  auto [status, out] = testing::RunCommand({testing::BinaryPath("seekmap-eval"), "slam", "--log",
                                            prefix, "--out", poses, "--state-out", state});
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  EXPECT_THAT(out, ::testing::HasSubstr("real-time factor"));

  int lines = 0;
  {
    std::ifstream in(poses);
    std::string line;
    while (std::getline(in, line)) ++lines;
  }
  EXPECT_EQ(lines, 4000) << "one pose per laser scan";

  auto [rstatus, rout] =
      testing::RunCommand({testing::BinaryPath("seekmap-eval"), "relations", "--poses", poses,
                           "--relations", data + "/intel.relations", "--allow-missing"});
  ASSERT_TRUE(WIFEXITED(rstatus) && WEXITSTATUS(rstatus) == 0) << rout;
  const double translational = MeanAfter(rout, "translational error [m]");
  const double rotational = MeanAfter(rout, "rotational error [deg]");
  ASSERT_GE(translational, 0.0) << rout;
  ASSERT_GE(rotational, 0.0) << rout;
  std::cout << "intel prefix: translational " << translational << " m, rotational " << rotational
            << " deg\n"
            << out << rout;
  EXPECT_LT(translational, SLAM_PREFIX_MAX_TRANSLATIONAL_M);
  EXPECT_LT(rotational, SLAM_PREFIX_MAX_ROTATIONAL_DEG);

  // Localisation in the saved map over the same scans, from an unknown
  // start (global search first): nearly every scan localised, as accurate
  // as mapping. Measured: 3816 of 4000 scans; the first 184 are ambiguous
  // (three places score within 0.08 of each other while the robot turns on
  // the spot at the start, 36 s), and a single hypothesis is confirmed
  // after that; 0.0143 m on the whole log. The bounds are the mapping ones.
  const std::string localized = dir + "/localized.txt";
  auto [lstatus, lout] =
      testing::RunCommand({testing::BinaryPath("seekmap-eval"), "localize", "--state", state,
                           "--log", prefix, "--out", localized});
  ASSERT_TRUE(WIFEXITED(lstatus) && WEXITSTATUS(lstatus) == 0) << lout;
  int localized_lines = 0;
  {
    std::ifstream in(localized);
    std::string line;
    while (std::getline(in, line)) ++localized_lines;
  }
  EXPECT_GE(localized_lines, 3750) << lout;
  auto [rlstatus, rlout] =
      testing::RunCommand({testing::BinaryPath("seekmap-eval"), "relations", "--poses", localized,
                           "--relations", data + "/intel.relations", "--allow-missing"});
  ASSERT_TRUE(WIFEXITED(rlstatus) && WEXITSTATUS(rlstatus) == 0) << rlout;
  std::cout << lout << rlout;
  EXPECT_LT(MeanAfter(rlout, "translational error [m]"), SLAM_PREFIX_MAX_TRANSLATIONAL_M);
  EXPECT_LT(MeanAfter(rlout, "rotational error [deg]"), SLAM_PREFIX_MAX_ROTATIONAL_DEG);
}

}  // namespace
}  // namespace seekmap
