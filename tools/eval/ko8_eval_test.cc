// KO8 regression of the RFCH detector: the first 10 scenes of each object,
// plain protocol (datasets.md section 1), seed-faithful and improved
// configurations. Label "eval" (reads real data, a few seconds in Release).
// Skips loudly when the data is absent.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "tools/eval/ko8_command.h"

namespace seekmap::eval {
namespace {

std::string Ko8Dir() {
  const char* env = std::getenv("SEEKMAP_DATA");
  const std::string root = env != nullptr && env[0] != '\0' ? env : SEEKMAP_DATA_DEFAULT;
  return root + "/objects/ko8_single";
}

// `shape_weight` < 0: the method's default.
Ko8Report RunSubset(const std::string& method, const std::string& protocol = "plain",
                    double shape_weight = -1) {
  Ko8Options options;
  options.data_dir = Ko8Dir();
  options.protocol = protocol;
  options.max_scenes_per_object = 10;
  options.detect.method = method;
  options.detect.threads = 2;
  if (protocol == "mosaic") options.detect.width = 640;  // the 1280 px mosaic halved
  std::vector<std::string> given;
  if (shape_weight >= 0) {
    options.detect.shape_weight = shape_weight;
    given.push_back("--shape-weight");
  }
  EXPECT_TRUE(ApplyMethodDefaults(given, &options.detect).ok());
  absl::StatusOr<Ko8Report> report = RunKo8(options, nullptr, nullptr);
  EXPECT_TRUE(report.ok()) << report.status();
  if (report.ok()) {
    std::printf("KO8 %s, 10 scenes per object, %s, shape weight %.1f: %d/%d = %.1f%%\n",
                protocol.c_str(), method.c_str(), options.detect.shape_weight, report->hits,
                report->scenes, 100.0 * report->Rate());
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

// Measured on these subsets (80 scenes each; Release, docs/vision-eval.md):
// plain rfch 38/80 = 47.5%, rfch+ 62/80 = 77.5% (46/80 = 57.5% before the
// edge-shape re-ranking); mosaic rfch+ 56/80 = 70.0%, 45/80 = 56.2% without
// the re-ranking. Bounds about 5 points below.
TEST_F(Ko8EvalTest, SeedFaithfulRfchPlainSubset) {
  const Ko8Report r = RunSubset("rfch");
  ASSERT_EQ(r.scenes, 80);
  EXPECT_GE(r.Rate(), 0.42) << r.hits << " of " << r.scenes;
}

TEST_F(Ko8EvalTest, ImprovedRfchPlainSubset) {
  const Ko8Report r = RunSubset("rfch+");
  ASSERT_EQ(r.scenes, 80);
  EXPECT_GE(r.Rate(), 0.70) << r.hits << " of " << r.scenes;
}

// The headline protocol; the edge-shape re-ranking must earn its place.
TEST_F(Ko8EvalTest, ImprovedRfchMosaicSubsetAndTheShapeReranking) {
  const Ko8Report with = RunSubset("rfch+", "mosaic");
  const Ko8Report without = RunSubset("rfch+", "mosaic", 0.0);
  ASSERT_EQ(with.scenes, 80);
  EXPECT_GE(with.Rate(), 0.63) << with.hits << " of " << with.scenes;
  EXPECT_GT(with.hits, without.hits + 4);
}

}  // namespace
}  // namespace seekmap::eval
