// KO8 regression of the RFCH detector: the first 10 scenes of each object,
// plain protocol (datasets.md section 1), seed-faithful and improved
// configurations. Label "eval" (reads real data, a few seconds in Release).
// Skips loudly when the data is absent.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "gtest/gtest.h"
#include "tools/eval/ko8_command.h"

namespace seekmap::eval {
namespace {

std::string Ko8Dir() {
  const char* env = std::getenv("SEEKMAP_DATA");
  const std::string root = env != nullptr && env[0] != '\0' ? env : SEEKMAP_DATA_DEFAULT;
  return root + "/objects/ko8_single";
}

Ko8Report RunSubset(const std::string& method) {
  Ko8Options options;
  options.data_dir = Ko8Dir();
  options.max_scenes_per_object = 10;
  options.detect.method = method;
  options.detect.threads = 2;
  EXPECT_TRUE(ApplyMethodDefaults({}, &options.detect).ok());
  absl::StatusOr<Ko8Report> report = RunKo8(options, nullptr, nullptr);
  EXPECT_TRUE(report.ok()) << report.status();
  if (report.ok()) {
    std::printf("KO8 plain, 10 scenes per object, %s: %d/%d = %.1f%%\n", method.c_str(),
                report->hits, report->scenes, 100.0 * report->Rate());
  }
  return report.ok() ? *report : Ko8Report();
}

class Ko8EvalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::is_directory(Ko8Dir() + "/single/test")) {
      GTEST_SKIP() << "KO8 data not found at " << Ko8Dir()
                   << " (set SEEKMAP_DATA): THE DETECTOR IS NOT EVALUATED";
    }
  }
};

TEST_F(Ko8EvalTest, ParsesBothBoxFormats) {
  absl::StatusOr<Ko8Box> a = ParseKo8Box("282.0 237.0 140.0 130.0\n");
  ASSERT_TRUE(a.ok());
  EXPECT_DOUBLE_EQ(a->cx, 282.0);
  absl::StatusOr<Ko8Box> b = ParseKo8Box("313,2.265000e+02,226,107");
  ASSERT_TRUE(b.ok());
  EXPECT_DOUBLE_EQ(b->cy, 226.5);
  EXPECT_TRUE(b->Contains(313 + 113, 226.5));
  EXPECT_FALSE(b->Contains(313 + 114, 226.5));
  EXPECT_FALSE(ParseKo8Box("1 2 3").ok());
}

// Measured on this subset (80 scenes) when the bounds were set (Release,
// 2026-12-13): rfch 38/80 = 47.5%, rfch+ 46/80 = 57.5% (docs/vision-eval.md).
// Bounds about 5 points below.
TEST_F(Ko8EvalTest, SeedFaithfulRfchPlainSubset) {
  const Ko8Report r = RunSubset("rfch");
  ASSERT_EQ(r.scenes, 80);
  EXPECT_GE(r.Rate(), 0.42) << r.hits << " of " << r.scenes;
}

TEST_F(Ko8EvalTest, ImprovedRfchPlainSubset) {
  const Ko8Report r = RunSubset("rfch+");
  ASSERT_EQ(r.scenes, 80);
  EXPECT_GE(r.Rate(), 0.52) << r.hits << " of " << r.scenes;
}

}  // namespace
}  // namespace seekmap::eval
