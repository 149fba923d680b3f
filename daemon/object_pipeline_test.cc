#include "daemon/object_pipeline.h"

#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "seekmap/v1/object_model.pb.h"

namespace seekmap::daemon {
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
  t.loaded = t.taught.ok() ? ParseObjectModel(1, "box", kObjectModelFormatVersion, t.taught->model)
                           : absl::StatusOr<LoadedObject>(t.taught.status());
  return t;
}

TEST(ObjectPipelineTest, TaughtModelsCarryTheirShapeAndCorruptShapesAreRefused) {
  Taught t = TeachBox();
  ASSERT_TRUE(t.loaded.ok()) << t.loaded.status();
  const absl::StatusOr<TaughtObject>& taught = t.taught;
  const absl::StatusOr<LoadedObject>& loaded = t.loaded;
  ASSERT_TRUE(loaded->shape.has_value());
  EXPECT_GE(loaded->shape->points.size(), 40u);
  // At detection scale (320 of 640): the box's 120 x 90 px halved.
  EXPECT_NEAR(loaded->shape->width, 60, 1);
  EXPECT_NEAR(loaded->shape->height, 45, 1);

  v1::StoredObjectModel stored;
  ASSERT_TRUE(stored.ParseFromString(taught->model));
  // Models taught before the shape existed load without one.
  v1::StoredObjectModel old = stored;
  old.clear_shape();
  absl::StatusOr<LoadedObject> without =
      ParseObjectModel(1, "box", kObjectModelFormatVersion, old.SerializeAsString());
  ASSERT_TRUE(without.ok()) << without.status();
  EXPECT_FALSE(without->shape.has_value());
  // Corrupt shapes refuse the model, naming it.
  v1::StoredObjectModel bad_bin = stored;
  bad_bin.mutable_shape()->set_points(2, 9);
  v1::StoredObjectModel odd = stored;
  odd.mutable_shape()->add_points(1);
  v1::StoredObjectModel no_box = stored;
  no_box.mutable_shape()->set_width(0);
  v1::StoredObjectModel too_many = stored;
  for (int i = 0; i < 3 * 4096; ++i) too_many.mutable_shape()->add_points(0);
  for (const v1::StoredObjectModel* bad : {&bad_bin, &odd, &no_box, &too_many}) {
    absl::StatusOr<LoadedObject> refused =
        ParseObjectModel(1, "box", kObjectModelFormatVersion, bad->SerializeAsString());
    EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_NE(refused.status().message().find("'box': stored shape model is corrupt"),
              std::string::npos)
        << refused.status();
  }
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
}  // namespace seekmap::daemon
