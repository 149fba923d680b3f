#include "core/vision/teaching.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

namespace seekmap::vision {
namespace {

// A smooth random texture (seeded), BGR.
cv::Mat Texture(int width, int height, uint32_t seed) {
  cv::Mat small(height / 8, width / 8, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(small, cv::RNG::UNIFORM, 40, 200);
  cv::Mat texture;
  cv::resize(small, texture, {width, height}, 0, 0, cv::INTER_CUBIC);
  return texture;
}

cv::Mat AddNoise(const cv::Mat& image, double sigma, uint32_t seed) {
  cv::Mat noise(image.size(), CV_16SC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0, sigma);
  cv::Mat out;
  cv::Mat image16;
  image.convertTo(image16, CV_16SC3);
  cv::add(image16, noise, image16);
  image16.convertTo(out, CV_8UC3);
  return out;
}

double IoU(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat i, u;
  cv::bitwise_and(a > 0, b > 0, i);
  cv::bitwise_or(a > 0, b > 0, u);
  return static_cast<double>(cv::countNonZero(i)) / std::max(1, cv::countNonZero(u));
}

struct Pair {
  cv::Mat background, with_object, truth;
};

Pair MakePair(uint32_t seed) {
  Pair p;
  const cv::Mat clean = Texture(640, 480, seed);
  cv::Mat object = clean.clone();
  p.truth = cv::Mat::zeros(clean.size(), CV_8UC1);
  cv::ellipse(p.truth, {300, 220}, {90, 60}, 20, 0, 360, cv::Scalar(255), cv::FILLED);
  // The object: its own texture, darker than the background's range.
  const cv::Mat object_texture = Texture(640, 480, seed + 1000) * 0.4;
  object_texture.copyTo(object, p.truth);
  p.background = AddNoise(clean, 3.0, seed + 1);
  p.with_object = AddNoise(object, 3.0, seed + 2);
  return p;
}

TEST(TeachingTest, RecoversSyntheticObject) {
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    const Pair p = MakePair(seed);
    const absl::StatusOr<TeachingResult> result = TeachFromPair(p.background, p.with_object);
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_GT(IoU(result->mask, p.truth), 0.95) << "seed " << seed;
    EXPECT_GT(result->threshold, 3);
    const cv::Rect truth_box = cv::boundingRect(p.truth);
    EXPECT_NEAR(result->bounding_box.x, truth_box.x, 3);
    EXPECT_NEAR(result->bounding_box.width, truth_box.width, 6);
    EXPECT_EQ(result->mask_pixels, cv::countNonZero(result->mask));
    // Background of the masked image is black, object pixels are the image's.
    EXPECT_EQ(result->masked_image.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 0));
    EXPECT_EQ(result->masked_image.at<cv::Vec3b>(220, 300), p.with_object.at<cv::Vec3b>(220, 300));
  }
}

TEST(TeachingTest, HistogramSearchEqualsNaiveSearch) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 6; ++trial) {
    const Pair p = MakePair(100 + trial);
    const cv::Mat diff = DifferenceImage(p.background, p.with_object);
    TeachingOptions options;
    options.discarded_pixel_penalty = std::uniform_real_distribution<double>(0.0, 0.2)(rng);
    const ThresholdChoice fast = SearchThreshold(diff, options);
    const ThresholdChoice naive = SearchThresholdNaive(diff, options);
    EXPECT_EQ(fast.threshold, naive.threshold);
    EXPECT_EQ(fast.kept_pixels, naive.kept_pixels);
    EXPECT_DOUBLE_EQ(fast.score, naive.score);
  }
  // Random difference values, small image.
  cv::Mat diff(37, 53, CV_8UC1);
  cv::RNG(3).fill(diff, cv::RNG::UNIFORM, 0, 256);
  const ThresholdChoice fast = SearchThreshold(diff, TeachingOptions());
  const ThresholdChoice naive = SearchThresholdNaive(diff, TeachingOptions());
  EXPECT_EQ(fast.threshold, naive.threshold);
  EXPECT_DOUBLE_EQ(fast.score, naive.score);
}

TEST(TeachingTest, CompensatesExposureChange) {
  // Gain 0.8 and offset +25 on the with-object view (auto exposure).
  const Pair p = MakePair(21);
  cv::Mat darker;
  p.with_object.convertTo(darker, CV_8UC3, 0.8, 25);
  const absl::StatusOr<TeachingResult> result = TeachFromPair(p.background, darker);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_GT(IoU(result->mask, p.truth), 0.9);
  const cv::Mat mapped = CompensateBrightness(p.background, darker);
  cv::Mat expected;
  p.background.convertTo(expected, CV_8UC3, 0.8, 25);
  cv::Mat outside = cv::Mat(p.truth == 0);
  EXPECT_LT(cv::norm(mapped, expected, cv::NORM_L1, outside) / cv::countNonZero(outside), 3 * 2.0);
}

TEST(TeachingTest, GreyImagesWork) {
  const Pair p = MakePair(9);
  cv::Mat a, b;
  cv::cvtColor(p.background, a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(p.with_object, b, cv::COLOR_BGR2GRAY);
  const absl::StatusOr<TeachingResult> result = TeachFromPair(a, b);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_GT(IoU(result->mask, p.truth), 0.9);
}

void ExpectError(const absl::Status& status, const std::string& fragment) {
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << status;
  EXPECT_NE(std::string(status.message()).find(fragment), std::string::npos) << status;
}

TEST(TeachingTest, PairErrorsSayWhatIsWrong) {
  const Pair p = MakePair(11);
  ExpectError(TeachFromPair(cv::Mat(), p.with_object).status(), "empty");
  ExpectError(TeachFromPair(p.background, p.with_object(cv::Rect(0, 0, 320, 240))).status(),
              "sizes differ");
  ExpectError(TeachFromPair(p.background, p.background).status(), "no difference");
  ExpectError(TeachFromPair(p.background(cv::Rect(0, 0, 20, 20)).clone(),
                            p.with_object(cv::Rect(0, 0, 20, 20)).clone())
                  .status(),
              "too small");
  cv::Mat big(100, 5000, CV_8UC3, cv::Scalar::all(0));
  ExpectError(TeachFromPair(big, big).status(), "too large");
  // The light changed (uniformly): compensated, nothing else changed.
  cv::Mat brighter = p.background + cv::Scalar::all(60);
  ExpectError(TeachFromPair(p.background, brighter).status(), "no difference");
  // Without compensation the whole view differs: mask too large.
  TeachingOptions uncompensated;
  uncompensated.compensate_brightness = false;
  ExpectError(TeachFromPair(p.background, brighter, uncompensated).status(), "too large");
  // Most of the view changed (the camera moved): too large either way.
  cv::Mat moved = p.background.clone();
  Texture(640, 480, 77)(cv::Rect(0, 0, 640, 400)).copyTo(moved(cv::Rect(0, 0, 640, 400)));
  ExpectError(TeachFromPair(p.background, moved).status(), "too large");
  // A change of a few pixels only: too small or removed as noise.
  cv::Mat speck = p.background.clone();
  cv::rectangle(speck, {100, 100, 4, 4}, cv::Scalar(255, 255, 255), cv::FILLED);
  const absl::Status tiny = TeachFromPair(p.background, speck).status();
  EXPECT_FALSE(tiny.ok());
  EXPECT_EQ(tiny.code(), absl::StatusCode::kInvalidArgument);
  TeachingOptions bad;
  bad.erode_kernel_px = 2;
  ExpectError(TeachFromPair(p.background, p.with_object, bad).status(), "erode_kernel_px");
}

TEST(TeachingTest, FromMask) {
  const Pair p = MakePair(12);
  const absl::StatusOr<TeachingResult> result = TeachFromMask(p.with_object, p.truth);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->mask_pixels, cv::countNonZero(p.truth));
  EXPECT_EQ(result->bounding_box, cv::boundingRect(p.truth));
  EXPECT_EQ(result->threshold, -1);

  ExpectError(TeachFromMask(p.with_object, cv::Mat()).status(), "mask image is empty");
  ExpectError(TeachFromMask(p.with_object, cv::Mat::zeros(480, 640, CV_8UC1)).status(),
              "mask is empty");
  ExpectError(TeachFromMask(p.with_object, p.truth(cv::Rect(0, 0, 100, 100))).status(),
              "mask is 100x100");
  cv::Mat small_mask = cv::Mat::zeros(480, 640, CV_8UC1);
  small_mask(cv::Rect(10, 10, 5, 5)) = 1;
  ExpectError(TeachFromMask(p.with_object, small_mask).status(), "too small");
  cv::Mat huge_mask(480, 640, CV_8UC1, cv::Scalar(1));
  ExpectError(TeachFromMask(p.with_object, huge_mask).status(), "too large");
  cv::Mat float_mask(480, 640, CV_32FC1, cv::Scalar(1));
  ExpectError(TeachFromMask(p.with_object, float_mask).status(), "8UC1");
}

}  // namespace
}  // namespace seekmap::vision
