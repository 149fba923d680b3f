// Functional test of teaching on real images: each KO8 training object (its
// photo and hand-drawn mask) is composited onto each of the 100 KO8 negative
// kitchen photos, at a seeded random scale and position. The with-object view
// also gets a global brightness change (gain 0.95..1.05, offset -10..+10 grey
// levels: auto exposure between the two shots) and both views independent
// Gaussian sensor noise (sigma 3). Teaching must recover the pasted mask.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/vision/teaching.h"

namespace seekmap::vision {
namespace {

std::string DataRoot() {
  const char* env = std::getenv("SEEKMAP_DATA");
  return env != nullptr && env[0] != '\0' ? env : SEEKMAP_DATA_DEFAULT;
}

double IoU(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat i, u;
  cv::bitwise_and(a > 0, b > 0, i);
  cv::bitwise_or(a > 0, b > 0, u);
  return static_cast<double>(cv::countNonZero(i)) / std::max(1, cv::countNonZero(u));
}

cv::Mat Noisy(const cv::Mat& image, double gain, double offset, double sigma, cv::RNG& rng) {
  cv::Mat f;
  image.convertTo(f, CV_32FC3, gain, offset);
  cv::Mat noise(image.size(), CV_32FC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, sigma);
  f += noise;
  cv::Mat out;
  f.convertTo(out, CV_8UC3);
  return out;
}

TEST(TeachingKo8Test, CompositesOnNegativesRecoverTheMask) {
  const std::string root = DataRoot() + "/objects/ko8_single";
  if (!std::filesystem::exists(root + "/negative/negative_000001.jpg")) {
    GTEST_SKIP() << "KO8 data not found under " << root
                 << " (set SEEKMAP_DATA): teaching functional test NOT RUN";
  }
  const std::vector<std::string> objects = {"bakingpan", "colander", "cup",    "pitcher",
                                            "saucepan",  "scissors", "shaker", "thermos"};
  std::vector<cv::Mat> negatives;
  for (int i = 1; i <= 100; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "/negative/negative_%06d.jpg", i);
    cv::Mat image = cv::imread(root + name, cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << name;
    if (image.size() != cv::Size(640, 480)) cv::resize(image, image, {640, 480});
    negatives.push_back(image);
  }
  std::mt19937 rng(20261213);
  cv::RNG cv_rng(42);
  int pairs = 0, passed = 0, failed_to_teach = 0;
  double iou_sum = 0.0;
  for (const std::string& object : objects) {
    const std::string dir = root + "/single/train/" + object + "/";
    const cv::Mat image = cv::imread(dir + object + ".jpg", cv::IMREAD_COLOR);
    const cv::Mat mask = cv::imread(dir + object + "_mask.png", cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty() || mask.empty()) << object;
    const cv::Rect box = cv::boundingRect(mask > 0);
    const cv::Mat crop = image(box);
    const cv::Mat crop_mask = mask(box) > 0;
    int object_passed = 0;
    double object_iou = 0.0;
    for (const cv::Mat& negative : negatives) {
      // Scale so the object fits: its box becomes 30..60% of the largest
      // size that fits the scene.
      const double fit = std::min(static_cast<double>(negative.cols) / box.width,
                                  static_cast<double>(negative.rows) / box.height);
      const double scale = fit * std::uniform_real_distribution<double>(0.3, 0.6)(rng);
      const cv::Size size(std::max(8, static_cast<int>(box.width * scale)),
                          std::max(8, static_cast<int>(box.height * scale)));
      cv::Mat object_scaled, mask_scaled;
      cv::resize(crop, object_scaled, size, 0, 0, cv::INTER_AREA);
      cv::resize(crop_mask, mask_scaled, size, 0, 0, cv::INTER_LINEAR);
      mask_scaled = mask_scaled >= 128;
      const int x = std::uniform_int_distribution<int>(0, negative.cols - size.width)(rng);
      const int y = std::uniform_int_distribution<int>(0, negative.rows - size.height)(rng);
      cv::Mat composite = negative.clone();
      cv::Mat truth = cv::Mat::zeros(negative.size(), CV_8UC1);
      object_scaled.copyTo(composite(cv::Rect(x, y, size.width, size.height)), mask_scaled);
      mask_scaled.copyTo(truth(cv::Rect(x, y, size.width, size.height)));

      const double gain = std::uniform_real_distribution<double>(0.95, 1.05)(rng);
      const double offset = std::uniform_real_distribution<double>(-10.0, 10.0)(rng);
      const cv::Mat background = Noisy(negative, 1.0, 0.0, 3.0, cv_rng);
      const cv::Mat with_object = Noisy(composite, gain, offset, 3.0, cv_rng);

      ++pairs;
      const absl::StatusOr<TeachingResult> result = TeachFromPair(background, with_object);
      double iou = 0.0;
      if (result.ok()) {
        iou = IoU(result->mask, truth);
      } else {
        ++failed_to_teach;
      }
      iou_sum += iou;
      object_iou += iou;
      if (iou >= 0.85) {
        ++passed;
        ++object_passed;
      }
    }
    std::printf("teaching ko8 %-10s IoU>=0.85 in %3d/%zu pairs, mean IoU %.3f\n", object.c_str(),
                object_passed, negatives.size(), object_iou / negatives.size());
  }
  const double rate = static_cast<double>(passed) / pairs;
  std::printf(
      "teaching ko8 overall: IoU>=0.85 in %d/%d pairs = %.1f%% (target 90%%), mean IoU %.3f, "
      "%d pairs refused\n",
      passed, pairs, 100.0 * rate, iou_sum / pairs, failed_to_teach);
  // Measured 781/800 = 97.6% (mean IoU 0.971) with the defaults; the bound is
  // slightly relaxed so that a harmless change of rounding does not fail it.
  // (With gain 0.9..1.1 and offset -20..+20 instead: 777/800 = 97.1%.)
  EXPECT_GE(rate, 0.95);
}

}  // namespace
}  // namespace seekmap::vision
