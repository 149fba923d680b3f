#include "tools/eval/baselines.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace seekmap::eval {
namespace {

// A greyish smooth background and a colourful textured object (an ellipse of
// random saturated blobs with black-white detail for SIFT), seeded.
struct Synthetic {
  BaselineObject object;
  cv::Mat scene;
  cv::Point2d centre;  // object centre in the scene
};

Synthetic Make() {
  Synthetic s;
  cv::RNG rng(17);
  cv::Mat small(30, 40, CV_8UC3);
  rng.fill(small, cv::RNG::UNIFORM, 90, 140);
  cv::resize(small, s.scene, {320, 240}, 0, 0, cv::INTER_CUBIC);

  cv::Mat object(90, 110, CV_8UC3);
  cv::Mat blobs(9, 11, CV_8UC3);
  rng.fill(blobs, cv::RNG::UNIFORM, 0, 256);
  cv::resize(blobs, object, object.size(), 0, 0, cv::INTER_NEAREST);
  for (int i = 0; i < 25; ++i) {
    cv::circle(object, {rng.uniform(0, 110), rng.uniform(0, 90)}, rng.uniform(3, 9),
               i % 2 ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 255, 0), cv::FILLED);
    cv::line(object, {rng.uniform(0, 110), rng.uniform(0, 90)},
             {rng.uniform(0, 110), rng.uniform(0, 90)}, cv::Scalar(0, 0, 0), 2);
  }
  cv::Mat mask = cv::Mat::zeros(object.size(), CV_8UC1);
  cv::ellipse(mask, {55, 45}, {52, 42}, 0, 0, 360, cv::Scalar(255), cv::FILLED);
  s.object = {"thing", object, mask};

  const cv::Rect where(190, 120, 110, 90);
  object.copyTo(s.scene(where), mask);
  s.centre = {where.x + 55.0, where.y + 45.0};
  return s;
}

class BaselinesTest : public testing::TestWithParam<std::string> {};

TEST_P(BaselinesTest, FindsPastedObject) {
  const Synthetic s = Make();
  absl::StatusOr<std::unique_ptr<BaselineDetector>> detector = CreateBaselineDetector(GetParam());
  ASSERT_TRUE(detector.ok()) << detector.status();
  ASSERT_TRUE((*detector)->AddObject(s.object).ok());
  const absl::StatusOr<BaselineHypothesis> h = (*detector)->Strongest(s.scene, "thing");
  ASSERT_TRUE(h.ok()) << h.status();
  EXPECT_LT(std::hypot(h->x - s.centre.x, h->y - s.centre.y), 15.0)
      << GetParam() << " found (" << h->x << ", " << h->y << ")";
}

TEST_P(BaselinesTest, Errors) {
  const Synthetic s = Make();
  std::unique_ptr<BaselineDetector> detector = *CreateBaselineDetector(GetParam());
  EXPECT_EQ(detector->Strongest(s.scene, "thing").status().code(), absl::StatusCode::kNotFound);
  ASSERT_TRUE(detector->AddObject(s.object).ok());
  EXPECT_EQ(detector->AddObject(s.object).code(), absl::StatusCode::kInvalidArgument);
  BaselineObject empty_mask = s.object;
  empty_mask.name = "empty";
  empty_mask.mask = cv::Mat::zeros(s.object.mask.size(), CV_8UC1);
  EXPECT_EQ(detector->AddObject(empty_mask).code(), absl::StatusCode::kInvalidArgument);
  BaselineObject wrong_size = s.object;
  wrong_size.name = "wrong";
  wrong_size.mask = cv::Mat(10, 10, CV_8UC1, cv::Scalar(255));
  EXPECT_EQ(detector->AddObject(wrong_size).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(detector->Strongest(cv::Mat(), "thing").status().code(),
            absl::StatusCode::kInvalidArgument);
}

INSTANTIATE_TEST_SUITE_P(AllMethods, BaselinesTest,
                         testing::Values("backproject", "sift", "template"));

TEST(BaselinesFactoryTest, UnknownMethodIsNotFound) {
  EXPECT_EQ(CreateBaselineDetector("rfch").status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace seekmap::eval
