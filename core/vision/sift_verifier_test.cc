#include "core/vision/sift_verifier.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace seekmap::vision {
namespace {

// A textured patch: random blocks, circles and lines (seeded).
cv::Mat Textured(cv::Size size, uint32_t seed) {
  cv::RNG rng(seed);
  cv::Mat blocks(size.height / 10, size.width / 10, CV_8UC3);
  rng.fill(blocks, cv::RNG::UNIFORM, 0, 256);
  cv::Mat image;
  cv::resize(blocks, image, size, 0, 0, cv::INTER_NEAREST);
  for (int i = 0; i < 60; ++i) {
    cv::circle(image, {rng.uniform(0, size.width), rng.uniform(0, size.height)}, rng.uniform(2, 12),
               cv::Scalar(rng.uniform(0, 256), rng.uniform(0, 256), 0), cv::FILLED);
    cv::line(image, {rng.uniform(0, size.width), rng.uniform(0, size.height)},
             {rng.uniform(0, size.width), rng.uniform(0, size.height)}, cv::Scalar::all(0), 2);
  }
  return image;
}

// The object (seed 1) scaled by 1.4 and rotated by 12 degrees into a smooth
// scene; returns the scene and where the object centre lands.
cv::Mat SceneWithObject(const cv::Mat& object, cv::Point2d* centre) {
  cv::Mat small(48, 64, CV_8UC3);
  cv::RNG(99).fill(small, cv::RNG::UNIFORM, 60, 180);
  cv::Mat scene;
  cv::resize(small, scene, {640, 480}, 0, 0, cv::INTER_CUBIC);
  const cv::Point2f object_centre(object.cols / 2.0f, object.rows / 2.0f);
  cv::Mat warp = cv::getRotationMatrix2D(object_centre, 12.0, 1.4);
  *centre = {380.0, 250.0};
  warp.at<double>(0, 2) += centre->x - object_centre.x;
  warp.at<double>(1, 2) += centre->y - object_centre.y;
  cv::warpAffine(object, scene, warp, scene.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
  return scene;
}

TEST(SiftVerifierTest, RecognisesWarpedObjectNotUnrelatedScene) {
  const cv::Mat object = Textured({200, 150}, 1);
  const absl::StatusOr<SiftModel> model = BuildSiftModel(object);
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_GT(model->keypoints.size(), 40u);
  cv::Point2d centre;
  const cv::Mat scene = SceneWithObject(object, &centre);

  const absl::StatusOr<SiftVerification> v = VerifySift(*model, scene);
  ASSERT_TRUE(v.ok()) << v.status();
  std::printf("sift verifier: %d matches (need %d) on the warped object, model %zu keypoints\n",
              v->matches, v->required_matches, model->keypoints.size());
  EXPECT_TRUE(v->recognised) << v->matches << " of " << v->required_matches;
  EXPECT_LT(std::hypot(v->x - centre.x, v->y - centre.y), 30.0) << v->x << ", " << v->y;

  // The same scene without the object, and a different texture in its place.
  cv::Point2d unused;
  const cv::Mat other = SceneWithObject(Textured({200, 150}, 2), &unused);
  const absl::StatusOr<SiftVerification> none = VerifySift(*model, other);
  ASSERT_TRUE(none.ok());
  std::printf("sift verifier: %d matches on the unrelated scene\n", none->matches);
  EXPECT_FALSE(none->recognised) << none->matches << " of " << none->required_matches;

  // A region away from the object counts no (or few) matches.
  const absl::StatusOr<SiftVerification> elsewhere =
      VerifySift(*model, scene, cv::Rect(0, 0, 200, 150));
  ASSERT_TRUE(elsewhere.ok());
  EXPECT_FALSE(elsewhere->recognised);
  EXPECT_LT(elsewhere->matches, v->matches / 4);
}

TEST(SiftVerifierTest, ThresholdIsObjectDependent) {
  SiftModel model;
  model.keypoints.resize(400);
  EXPECT_EQ(RequiredMatches(model, {}), 20);  // 1/20
  model.keypoints.resize(40);
  EXPECT_EQ(RequiredMatches(model, {}), 6);  // the minimum
}

TEST(SiftVerifierTest, MaskRestrictsKeypoints) {
  const cv::Mat object = Textured({200, 150}, 3);
  cv::Mat mask = cv::Mat::zeros(object.size(), CV_8UC1);
  cv::rectangle(mask, {50, 40, 100, 70}, cv::Scalar(255), cv::FILLED);
  const absl::StatusOr<SiftModel> model = BuildSiftModel(object, mask);
  ASSERT_TRUE(model.ok()) << model.status();
  for (const cv::KeyPoint& k : model->keypoints) {
    EXPECT_TRUE(cv::Rect(49, 39, 102, 72).contains(k.pt)) << k.pt;
  }
  EXPECT_FALSE(BuildSiftModel(cv::Mat(100, 100, CV_8UC3, cv::Scalar::all(128))).ok());
  EXPECT_FALSE(BuildSiftModel(object, cv::Mat(10, 10, CV_8UC1)).ok());
  EXPECT_FALSE(BuildSiftModel(cv::Mat()).ok());
}

TEST(SiftVerifierTest, SerialisationRoundTrip) {
  const absl::StatusOr<SiftModel> model = BuildSiftModel(Textured({200, 150}, 4));
  ASSERT_TRUE(model.ok());
  const std::string bytes = SerializeSiftModel(*model);
  EXPECT_EQ(bytes.substr(0, 4), "SKSM");
  EXPECT_EQ(bytes[4], 1);
  const absl::StatusOr<SiftModel> parsed = ParseSiftModel(bytes);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->image_width, 200);
  EXPECT_EQ(parsed->image_height, 150);
  ASSERT_EQ(parsed->keypoints.size(), model->keypoints.size());
  for (size_t i = 0; i < model->keypoints.size(); ++i) {
    EXPECT_EQ(parsed->keypoints[i].pt, model->keypoints[i].pt);
    EXPECT_EQ(parsed->keypoints[i].size, model->keypoints[i].size);
    EXPECT_EQ(parsed->keypoints[i].angle, model->keypoints[i].angle);
    EXPECT_EQ(parsed->keypoints[i].octave, model->keypoints[i].octave);
  }
  EXPECT_EQ(cv::norm(parsed->descriptors, model->descriptors, cv::NORM_INF), 0.0);
  EXPECT_EQ(SerializeSiftModel(*parsed), bytes);
}

void ExpectInvalid(std::string_view bytes, const std::string& fragment) {
  const absl::Status status = ParseSiftModel(bytes).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << status;
  EXPECT_NE(std::string(status.message()).find(fragment), std::string::npos) << status;
}

TEST(SiftVerifierTest, CorruptDataIsRefusedClearly) {
  const absl::StatusOr<SiftModel> model = BuildSiftModel(Textured({200, 150}, 5));
  ASSERT_TRUE(model.ok());
  const std::string bytes = SerializeSiftModel(*model);
  ExpectInvalid("", "truncated");
  ExpectInvalid(bytes.substr(0, 10), "truncated");
  for (size_t cut : {size_t{21}, size_t{30}, bytes.size() / 2, bytes.size() - 1}) {
    ExpectInvalid(std::string_view(bytes).substr(0, cut), "truncated");
  }
  ExpectInvalid(bytes + "x", "trailing");
  std::string bad = bytes;
  bad[0] = 'X';
  ExpectInvalid(bad, "magic");
  bad = bytes;
  bad[4] = 2;
  ExpectInvalid(bad, "version 2");
  bad = bytes;
  bad[17] = 64;  // dims
  ExpectInvalid(bad, "descriptor length");
  bad = bytes;
  bad[16] = static_cast<char>(0x7F);  // count huge
  ExpectInvalid(bad, "truncated");
  bad = bytes;
  for (int i = 0; i < 4; ++i) bad[21 + i] = static_cast<char>(0xFF);  // first x = NaN
  ExpectInvalid(bad, "keypoint 0");
}

TEST(SiftVerifierTest, Errors) {
  const absl::StatusOr<SiftModel> model = BuildSiftModel(Textured({200, 150}, 6));
  ASSERT_TRUE(model.ok());
  EXPECT_FALSE(VerifySift(*model, cv::Mat()).ok());
  EXPECT_FALSE(VerifySift(SiftModel(), Textured({200, 150}, 6)).ok());
  EXPECT_FALSE(VerifySift(*model, Textured({200, 150}, 6), cv::Rect(500, 500, 10, 10)).ok());
  SiftVerifierOptions bad;
  bad.ratio = 1.5;
  EXPECT_FALSE(VerifySift(*model, Textured({200, 150}, 6), std::nullopt, bad).ok());
}

}  // namespace
}  // namespace seekmap::vision
