#include "daemon/convert/object_model.h"

#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "seekmap/v1/object_model.pb.h"

namespace seekmap::convert {
namespace {

using runtime::LoadedObject;
using runtime::ObjectModelData;

std::string Png(const cv::Mat& image) {
  std::vector<uint8_t> bytes;
  cv::imencode(".png", image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

// A red-and-white striped box on grey, 640 x 480, taught from its mask.
std::string TaughtBoxModel() {
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar::all(120));
  cv::Mat mask(480, 640, CV_8U, cv::Scalar(0));
  const cv::Rect box(260, 180, 120, 90);
  image(box).setTo(cv::Scalar(30, 30, 220));
  for (int x = box.x; x < box.x + box.width; x += 20) {
    image(cv::Rect(x, box.y, 8, box.height)).setTo(cv::Scalar::all(250));
  }
  mask(box).setTo(255);
  auto taught = runtime::TeachObject("box", Png(image), "", Png(mask), false,
                                     runtime::ObjectPipelineOptions());
  EXPECT_TRUE(taught.ok()) << taught.status();
  return taught.ok() ? SerializeObjectModel(*taught->model) : std::string();
}

absl::StatusOr<LoadedObject> Load(const std::string& blob) {
  absl::StatusOr<ObjectModelData> data = ParseObjectModel("box", kObjectModelFormatVersion, blob);
  if (!data.ok()) return data.status();
  return runtime::LoadObject(1, "box", *std::move(data));
}

TEST(ObjectModelTest, RoundTripsAndIsStableAcrossASecondRoundTrip) {
  const std::string blob = TaughtBoxModel();
  absl::StatusOr<ObjectModelData> parsed = ParseObjectModel("box", kObjectModelFormatVersion, blob);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(SerializeObjectModel(*parsed), blob);
  EXPECT_EQ(parsed->taught_width, 640);
  EXPECT_EQ(parsed->rfch.size(), 2u);
  EXPECT_TRUE(parsed->shape.has_value());
  EXPECT_TRUE(parsed->sift.has_value());
  EXPECT_EQ(ParseObjectModel("box", 2, blob).status().code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(ParseObjectModel("box", kObjectModelFormatVersion, "garbage").status().code(),
            absl::StatusCode::kFailedPrecondition);
}

TEST(ObjectModelTest, ModelsWithoutAShapeLoadAndCorruptShapesAreRefused) {
  v1::StoredObjectModel stored;
  ASSERT_TRUE(stored.ParseFromString(TaughtBoxModel()));
  // Models taught before the shape existed load without one.
  v1::StoredObjectModel old = stored;
  old.clear_shape();
  absl::StatusOr<LoadedObject> without = Load(old.SerializeAsString());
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
    absl::StatusOr<LoadedObject> refused = Load(bad->SerializeAsString());
    EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_NE(refused.status().message().find("'box': stored shape model is corrupt"),
              std::string::npos)
        << refused.status();
  }
}

}  // namespace
}  // namespace seekmap::convert
