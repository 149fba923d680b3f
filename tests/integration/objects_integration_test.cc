// TeachObject / DetectObjects against the real seekmapd over gRPC and REST,
// with the real SQLite store: teaching from a view pair and from a mask,
// dry runs, bad images refused with the store unchanged, detection of a
// taught object in a new scene.
#include <httplib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "google/protobuf/util/json_util.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "opencv2/core.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "seekmap/v1/object_service.grpc.pb.h"
#include "tests/testing/daemon_process.h"

namespace seekmap {
namespace {

using testing::DaemonProcess;
using ::testing::HasSubstr;

// A cluttered-looking background: smoothed colour noise.
cv::Mat Background(uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat small(48, 64, CV_8UC3);
  rng.fill(small, cv::RNG::UNIFORM, cv::Scalar::all(40), cv::Scalar::all(200));
  cv::Mat out;
  cv::resize(small, out, cv::Size(640, 480), 0, 0, cv::INTER_CUBIC);
  return out;
}

// A striped red/yellow/blue ellipse (colourful and textured) centred at c.
void DrawObject(cv::Mat* image, cv::Point c) {
  cv::Mat mask(image->size(), CV_8UC1, cv::Scalar(0));
  cv::ellipse(mask, c, cv::Size(45, 30), 0, 0, 360, cv::Scalar(255), cv::FILLED);
  for (int y = 0; y < image->rows; ++y) {
    for (int x = 0; x < image->cols; ++x) {
      if (!mask.at<uint8_t>(y, x)) continue;
      const int band = ((x - c.x + 100) / 6 + (y - c.y + 100) / 9) % 3;
      const cv::Vec3b colours[3] = {{20, 20, 220}, {30, 220, 240}, {200, 60, 20}};
      image->at<cv::Vec3b>(y, x) = colours[band];
    }
  }
}

std::string Png(const cv::Mat& m) {
  std::vector<uint8_t> out;
  cv::imencode(".png", m, out);
  return std::string(out.begin(), out.end());
}

class ObjectsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    DaemonProcess::Options options;
    options.state_dir = testing::MakeTempDir("objects");
    auto d = DaemonProcess::Start(options);
    ASSERT_TRUE(d.ok()) << d.status();
    daemon_ = std::move(*d);
    objects_ = v1::ObjectService::NewStub(daemon_->Channel());
  }
  void TearDown() override {
    if (HasFailure() && daemon_) std::cerr << "seekmapd stderr:\n" << daemon_->Stderr();
  }
  std::unique_ptr<grpc::ClientContext> Ctx() {
    auto ctx = std::make_unique<grpc::ClientContext>();
    ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    return ctx;
  }
  int CountObjects() {
    v1::ListObjectsResponse list;
    EXPECT_TRUE(objects_->ListObjects(Ctx().get(), {}, &list).ok());
    return list.objects_size();
  }
  grpc::Status Teach(const v1::TeachObjectRequest& req, v1::TeachObjectResponse* resp) {
    return objects_->TeachObject(Ctx().get(), req, resp);
  }

  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<v1::ObjectService::Stub> objects_;
};

TEST_F(ObjectsTest, TeachFromPairThenDetectInANewScene) {
  const cv::Mat background = Background(1);
  cv::Mat with_object = background.clone();
  DrawObject(&with_object, {200, 150});

  v1::TeachObjectRequest req;
  req.set_name("toy");
  req.set_background_image(Png(background));
  req.set_object_image(Png(with_object));
  req.set_dry_run(true);
  v1::TeachObjectResponse resp;
  ASSERT_TRUE(Teach(req, &resp).ok());
  EXPECT_EQ(resp.object().object_id(), 0u);  // dry run: nothing stored
  EXPECT_EQ(CountObjects(), 0);
  const double ellipse_area = M_PI * 45 * 30;
  EXPECT_NEAR(static_cast<double>(resp.mask_pixels()), ellipse_area, 0.1 * ellipse_area);
  EXPECT_NEAR(resp.bbox_x() + resp.bbox_width() / 2.0, 200, 4);
  EXPECT_NEAR(resp.bbox_y() + resp.bbox_height() / 2.0, 150, 4);
  EXPECT_GT(resp.threshold(), 0u);
  const cv::Mat mask =
      cv::imdecode(cv::Mat(1, static_cast<int>(resp.object().mask_png().size()), CV_8UC1,
                           const_cast<char*>(resp.object().mask_png().data())),
                   cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(mask.size(), with_object.size());

  // Accept the mask: teach with image + mask.
  v1::TeachObjectRequest accept;
  accept.set_name("toy");
  accept.set_object_image(req.object_image());
  accept.set_mask_png(resp.object().mask_png());
  ASSERT_TRUE(Teach(accept, &resp).ok());
  EXPECT_GT(resp.object().object_id(), 0u);
  EXPECT_GT(resp.clusters(), 0u);
  EXPECT_FALSE(resp.object().thumbnail_png().empty());
  EXPECT_EQ(CountObjects(), 1);
  EXPECT_EQ(Teach(accept, &resp).error_code(), grpc::StatusCode::ALREADY_EXISTS);

  // A new scene, the object elsewhere.
  cv::Mat scene = Background(7);
  DrawObject(&scene, {470, 330});
  v1::DetectObjectsRequest detect;
  detect.set_image(Png(scene));
  detect.set_verify(true);
  detect.set_vote_matrix(true);
  v1::DetectObjectsResponse found;
  const grpc::Status detected = objects_->DetectObjects(Ctx().get(), detect, &found);
  ASSERT_TRUE(detected.ok()) << detected.error_message();
  ASSERT_EQ(found.detections_size(), 1);
  const v1::ObjectDetection& d = found.detections(0);
  EXPECT_EQ(d.name(), "toy");
  EXPECT_LT(std::hypot(d.strongest().x() - 470, d.strongest().y() - 330), 40.0)
      << d.strongest().x() << ", " << d.strongest().y();
  EXPECT_GE(d.hypotheses_size(), 1);
  EXPECT_FALSE(d.vote_matrix_png().empty());
  EXPECT_GT(found.elapsed_ms(), 0.0);

  detect.add_names("nothing-like-it");
  EXPECT_EQ(objects_->DetectObjects(Ctx().get(), detect, &found).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);

  // REST mirror: base64 images in JSON.
  httplib::Client rest("127.0.0.1", daemon_->rest_port());
  rest.set_read_timeout(30, 0);
  detect.clear_names();
  detect.set_verify(false);
  std::string body;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(detect, &body).ok());
  auto res = rest.Post("/v1/objects:detect", body, "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200) << res->body;
  EXPECT_THAT(res->body, HasSubstr("\"toy\""));
}

TEST_F(ObjectsTest, BadImagesAreRefusedAndTheStoreIsUnchanged) {
  const cv::Mat background = Background(2);
  cv::Mat with_object = background.clone();
  DrawObject(&with_object, {320, 240});
  cv::Mat mask(background.size(), CV_8UC1, cv::Scalar(0));
  cv::circle(mask, {320, 240}, 40, cv::Scalar(255), cv::FILLED);

  struct Case {
    std::string what;
    v1::TeachObjectRequest req;
    std::string expect;
  };
  std::vector<Case> cases;
  const auto add = [&](std::string what, std::string expect, auto fill) {
    Case c{std::move(what), {}, std::move(expect)};
    c.req.set_name("thing");
    fill(&c.req);
    cases.push_back(std::move(c));
  };
  add("undecodable", "object_image: cannot decode", [&](v1::TeachObjectRequest* r) {
    r->set_object_image("not an image at all");
    r->set_mask_png(Png(mask));
  });
  add("no object image", "object_image: is required",
      [&](v1::TeachObjectRequest* r) { r->set_mask_png(Png(mask)); });
  add("both background and mask", "set exactly one", [&](v1::TeachObjectRequest* r) {
    r->set_object_image(Png(with_object));
    r->set_background_image(Png(background));
    r->set_mask_png(Png(mask));
  });
  add("identical views", "background_image, object_image", [&](v1::TeachObjectRequest* r) {
    r->set_object_image(Png(background));
    r->set_background_image(Png(background));
  });
  add("empty mask", "mask_png", [&](v1::TeachObjectRequest* r) {
    r->set_object_image(Png(with_object));
    r->set_mask_png(Png(cv::Mat(background.size(), CV_8UC1, cv::Scalar(0))));
  });
  add("huge mask", "mask_png", [&](v1::TeachObjectRequest* r) {
    r->set_object_image(Png(with_object));
    r->set_mask_png(Png(cv::Mat(background.size(), CV_8UC1, cv::Scalar(255))));
  });
  add("tiny image", "at least 64 x 48", [&](v1::TeachObjectRequest* r) {
    r->set_object_image(Png(cv::Mat(30, 40, CV_8UC3, cv::Scalar(1, 2, 3))));
    r->set_mask_png(Png(cv::Mat(30, 40, CV_8UC1, cv::Scalar(255))));
  });
  add("huge image", "at most 4096", [&](v1::TeachObjectRequest* r) {
    r->set_object_image(Png(cv::Mat(64, 5000, CV_8UC3, cv::Scalar(1, 2, 3))));
    r->set_mask_png(Png(cv::Mat(64, 5000, CV_8UC1, cv::Scalar(255))));
  });
  add("mask of another size", "mask_png: is 320 x 240", [&](v1::TeachObjectRequest* r) {
    r->set_object_image(Png(with_object));
    r->set_mask_png(Png(cv::Mat(240, 320, CV_8UC1, cv::Scalar(255))));
  });
  add("bad name", "name:", [&](v1::TeachObjectRequest* r) {
    r->set_name("   ");
    r->set_object_image(Png(with_object));
    r->set_mask_png(Png(mask));
  });
  for (const Case& c : cases) {
    v1::TeachObjectResponse resp;
    const grpc::Status st = Teach(c.req, &resp);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.what;
    EXPECT_THAT(st.error_message(), HasSubstr(c.expect)) << c.what;
  }
  EXPECT_EQ(CountObjects(), 0);

  v1::DetectObjectsRequest detect;
  detect.set_image(Png(with_object));
  v1::DetectObjectsResponse found;
  EXPECT_EQ(objects_->DetectObjects(Ctx().get(), detect, &found).error_code(),
            grpc::StatusCode::NOT_FOUND);
  detect.set_image("garbage");
  EXPECT_EQ(objects_->DetectObjects(Ctx().get(), detect, &found).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
}

std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The daemon's own pipeline on real cluttered scenes: the eight KO8 objects
// taught over gRPC from their training photo and mask, then found in the
// first five test scenes of each (plain protocol: the strongest hypothesis
// inside the labelled box).
TEST_F(ObjectsTest, Ko8ObjectsTaughtOverGrpcAreFoundInRealScenes) {
  const std::filesystem::path ko8 = testing::DataDir() + "/objects/ko8_single/single";
  if (!std::filesystem::exists(ko8)) {
    GTEST_SKIP() << "\n\n*** SKIPPED: KO8 data not found at " << ko8
                 << " (set SEEKMAP_DATA) ***\n\n";
  }
  const std::vector<std::string> names = {"bakingpan", "colander", "cup",    "pitcher",
                                          "saucepan",  "scissors", "shaker", "thermos"};
  for (const std::string& name : names) {
    v1::TeachObjectRequest req;
    req.set_name(name);
    req.set_object_image(ReadFile(ko8 / "train" / name / (name + ".jpg")));
    req.set_mask_png(ReadFile(ko8 / "train" / name / (name + "_mask.png")));
    v1::TeachObjectResponse resp;
    const grpc::Status st = Teach(req, &resp);
    ASSERT_TRUE(st.ok()) << name << ": " << st.error_message();
  }
  int hits = 0, scenes = 0;
  for (const std::string& name : names) {
    for (int i = 1; i <= 5; ++i) {
      char stem[64];
      std::snprintf(stem, sizeof(stem), "%s_%03d", name.c_str(), i);
      std::string box_text = ReadFile(ko8 / "test" / name / (std::string(stem) + ".bbox"));
      for (char& c : box_text) c = c == ',' ? ' ' : c;
      double cx = 0, cy = 0, w = 0, h = 0;
      ASSERT_EQ(std::sscanf(box_text.c_str(), "%lf %lf %lf %lf", &cx, &cy, &w, &h), 4) << stem;
      v1::DetectObjectsRequest detect;
      detect.set_image(ReadFile(ko8 / "test" / name / (std::string(stem) + ".jpg")));
      detect.add_names(name);
      v1::DetectObjectsResponse found;
      const grpc::Status st = objects_->DetectObjects(Ctx().get(), detect, &found);
      ASSERT_TRUE(st.ok()) << stem << ": " << st.error_message();
      ASSERT_EQ(found.detections_size(), 1);
      const auto& best = found.detections(0).strongest();
      ++scenes;
      if (std::abs(best.x() - cx) <= w / 2 && std::abs(best.y() - cy) <= h / 2) ++hits;
    }
  }
  std::printf("daemon KO8 plain subset: %d of %d scenes (%.1f %%)\n", hits, scenes,
              100.0 * hits / scenes);
  // Measured 2026-12-13: see the issue note. The bound sits below it.
  EXPECT_GE(hits, 20);
}

}  // namespace
}  // namespace seekmap
