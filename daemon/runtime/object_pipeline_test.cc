#include "daemon/runtime/object_pipeline.h"

#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace seekmap::runtime {
namespace {

std::string Png(const cv::Mat& image) {
  std::vector<uint8_t> bytes;
  cv::imencode(".png", image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

// A red-and-white striped box on grey, 640 x 480, and its mask.
void Object(cv::Mat* image, cv::Mat* mask) {
  *image = cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(120));
  *mask = cv::Mat(480, 640, CV_8U, cv::Scalar(0));
  const cv::Rect box(260, 180, 120, 90);
  (*image)(box).setTo(cv::Scalar(30, 30, 220));
  for (int x = box.x; x < box.x + box.width; x += 20) {
    (*image)(cv::Rect(x, box.y, 8, box.height)).setTo(cv::Scalar::all(250));
  }
  (*mask)(box).setTo(255);
}

// The box taught from image + mask and loaded back as the store would.
struct Taught {
  cv::Mat image, mask;
  absl::StatusOr<TaughtObject> taught;
  absl::StatusOr<LoadedObject> loaded;
};

Taught TeachBox() {
  Taught t;
  Object(&t.image, &t.mask);
  t.taught = TeachObject("box", Png(t.image), "", Png(t.mask), false, ObjectPipelineOptions());
  t.loaded = t.taught.ok() ? absl::StatusOr<LoadedObject>(LoadObject(1, "box", *t.taught->model))
                           : absl::StatusOr<LoadedObject>(t.taught.status());
  return t;
}

TEST(ObjectPipelineTest, TaughtModelsCarryTheirShape) {
  Taught t = TeachBox();
  ASSERT_TRUE(t.loaded.ok()) << t.loaded.status();
  const absl::StatusOr<LoadedObject>& loaded = t.loaded;
  ASSERT_TRUE(loaded->shape.has_value());
  EXPECT_GE(loaded->shape->points.size(), 40u);
  // At detection scale (320 of 640): the box's 120 x 90 px halved.
  EXPECT_NEAR(loaded->shape->width, 60, 1);
  EXPECT_NEAR(loaded->shape->height, 45, 1);
  EXPECT_EQ(t.taught->model->taught_width, 640);
  EXPECT_EQ(loaded->rfch.size(), 1u);     // one training scale
  EXPECT_EQ(loaded->rfch[0].size(), 2u);  // 6d + 9d
  EXPECT_TRUE(loaded->sift.has_value());
}

TEST(ObjectPipelineTest, ADryRunTeachesNoModel) {
  cv::Mat image, mask;
  Object(&image, &mask);
  auto taught = TeachObject("box", Png(image), "", Png(mask), true, ObjectPipelineOptions());
  ASSERT_TRUE(taught.ok()) << taught.status();
  EXPECT_FALSE(taught->model.has_value());
  EXPECT_FALSE(taught->thumbnail_png.empty());
}

TEST(ObjectPipelineTest, DetectionWithTheShapeRerankingFindsTheObject) {
  Taught t = TeachBox();
  ASSERT_TRUE(t.loaded.ok()) << t.loaded.status();
  const absl::StatusOr<LoadedObject>& loaded = t.loaded;
  const cv::Mat& image = t.image;
  // The object moved to the lower left, a grey-on-grey outline of the same
  // size (no colour) at the upper right.
  cv::Mat scene(480, 640, CV_8UC3, cv::Scalar::all(120));
  image(cv::Rect(260, 180, 120, 90)).copyTo(scene(cv::Rect(60, 330, 120, 90)));
  cv::rectangle(scene, cv::Rect(450, 40, 120, 90), cv::Scalar::all(60), 3);
  for (const bool rerank : {false, true}) {
    ObjectPipelineOptions options;
    options.shape_rerank = rerank;
    absl::StatusOr<std::vector<ObjectDetectionResult>> found =
        DetectObjects(scene, {*loaded}, false, 4, false, options);
    ASSERT_TRUE(found.ok()) << found.status();
    ASSERT_EQ(found->size(), 1u);
    EXPECT_NEAR((*found)[0].strongest.x, 120, 40) << rerank;
    EXPECT_NEAR((*found)[0].strongest.y, 375, 40) << rerank;
  }
}

}  // namespace
}  // namespace seekmap::runtime
