// SIFT verification on the real KO8 photographs, with and without the
// geometric check: how often a model is recognised in the test scenes that
// show its object (in the labelled box, grown by half) and how often in
// kitchen photographs without it (the 100 negatives, whole view). A
// measurement (docs/search.md): it prints both rates per setting and checks
// only that every scene, negative and model was read. Every 4th scene and
// every 4th negative (label eval, about 45 s).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/vision/sift_verifier.h"

namespace seekmap::vision {
namespace {

std::string DataRoot() {
  const char* env = std::getenv("SEEKMAP_DATA");
  return env != nullptr && env[0] != '\0' ? env : SEEKMAP_DATA_DEFAULT;
}

// cx cy w h, separated by spaces or commas (datasets.md section 1).
bool ReadBox(const std::string& path, cv::Rect* box) {
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (char& c : text) {
    if (c == ',') c = ' ';
  }
  std::istringstream s(text);
  double cx, cy, w, h;
  if (!(s >> cx >> cy >> w >> h)) return false;
  *box = cv::Rect(static_cast<int>(cx - 0.75 * w), static_cast<int>(cy - 0.75 * h),
                  static_cast<int>(1.5 * w), static_cast<int>(1.5 * h));
  return true;
}

TEST(SiftKo8Test, MeasuresRecognitionInScenesAndNegatives) {
  const std::string root = DataRoot() + "/objects/ko8_single";
  if (!std::filesystem::exists(root)) {
    GTEST_SKIP() << "\n\n*** SKIPPED: KO8 not found under " << root << " (set SEEKMAP_DATA) ***\n";
  }
  const std::vector<std::string> objects = {"bakingpan", "colander", "cup",    "pitcher",
                                            "saucepan",  "scissors", "shaker", "thermos"};
  SiftVerifierOptions plain;
  plain.geometric_tolerance = 0.0;
  const SiftVerifierOptions checked;  // the default
  struct Count {
    int positives = 0, recognised = 0, negatives = 0, accepted = 0;
    long matches = 0, required = 0;
  } counts[2];
  std::vector<cv::Mat> negatives;
  for (int i = 1; i <= 100; i += 4) {
    char name[64];
    std::snprintf(name, sizeof name, "/negative/negative_%06d.jpg", i);
    negatives.push_back(cv::imread(root + name, cv::IMREAD_COLOR));
  }
  for (const std::string& o : objects) {
    const cv::Mat image = cv::imread(root + "/single/train/" + o + "/" + o + ".jpg");
    const cv::Mat mask =
        cv::imread(root + "/single/train/" + o + "/" + o + "_mask.png", cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty() || mask.empty()) << o;
    absl::StatusOr<SiftModel> model = BuildSiftModel(image, mask > 127);
    ASSERT_TRUE(model.ok()) << o << ": " << model.status();
    for (int k = 0; k < 2; ++k) {
      const SiftVerifierOptions& options = k == 0 ? plain : checked;
      for (int n = 1; n <= 100; n += 4) {
        char base[128];
        std::snprintf(base, sizeof base, "/single/test/%s/%s_%03d", o.c_str(), o.c_str(), n);
        const cv::Mat scene = cv::imread(root + base + ".jpg", cv::IMREAD_COLOR);
        cv::Rect box;
        if (scene.empty() || !ReadBox(root + base + ".bbox", &box)) continue;
        box &= cv::Rect(0, 0, scene.cols, scene.rows);
        absl::StatusOr<SiftVerification> v = VerifySift(*model, scene, box, options);
        ASSERT_TRUE(v.ok()) << v.status();
        ++counts[k].positives;
        counts[k].recognised += v->recognised;
        counts[k].matches += v->matches;
        counts[k].required += v->required_matches;
      }
      for (const cv::Mat& negative : negatives) {
        absl::StatusOr<SiftVerification> v = VerifySift(*model, negative, std::nullopt, options);
        ASSERT_TRUE(v.ok()) << v.status();
        ++counts[k].negatives;
        counts[k].accepted += v->recognised;
      }
    }
  }
  for (int k = 0; k < 2; ++k) {
    std::cout << (k == 0 ? "plain count    " : "geometric check") << ": recognised "
              << counts[k].recognised << "/" << counts[k].positives << " scenes with the object, "
              << "accepted " << counts[k].accepted << "/" << counts[k].negatives
              << " negatives; mean matches in the box "
              << static_cast<double>(counts[k].matches) / std::max(1, counts[k].positives)
              << ", required " << counts[k].required / std::max(1, counts[k].positives) << "\n";
  }
  for (const Count& c : counts) {
    EXPECT_EQ(c.positives, 200) << "every 4th of the 800 scenes";
    EXPECT_EQ(c.negatives, 200) << "25 negatives x 8 models";
  }
}

}  // namespace
}  // namespace seekmap::vision
