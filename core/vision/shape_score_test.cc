#include "core/vision/shape_score.h"

#include <cmath>
#include <random>
#include <vector>

#include "gtest/gtest.h"
#include "opencv2/imgproc.hpp"

namespace seekmap::vision {
namespace {

// A jug-like outline: a body with a handle, filled with `fill` on `back`.
void DrawObject(cv::Mat* image, cv::Point centre, double scale, uint8_t fill) {
  const auto p = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(centre.x + x * scale)),
                     static_cast<int>(std::lround(centre.y + y * scale)));
  };
  std::vector<cv::Point> body = {p(-20, -18), p(12, -18), p(16, 18), p(-24, 18)};
  cv::fillConvexPoly(*image, body, cv::Scalar::all(fill));
  cv::ellipse(*image, p(18, 0), cv::Size(static_cast<int>(9 * scale), static_cast<int>(11 * scale)),
              0, -90, 90, cv::Scalar::all(fill), static_cast<int>(std::lround(4 * scale)));
}

struct Training {
  cv::Mat image, mask;
};

Training Train(uint8_t back, uint8_t fill) {
  Training t;
  t.image = cv::Mat(100, 100, CV_8UC3, cv::Scalar::all(back));
  DrawObject(&t.image, {50, 50}, 1.0, fill);
  t.mask = cv::Mat(100, 100, CV_8U, cv::Scalar(0));
  DrawObject(&t.mask, {50, 50}, 1.0, 255);
  return t;
}

// Random straight strokes of every orientation: clutter.
cv::Mat Clutter(int width, int height, int strokes, uint32_t seed) {
  cv::Mat scene(height, width, CV_8UC3, cv::Scalar::all(128));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> x(0, width - 1), y(0, height - 1), grey(0, 255);
  for (int i = 0; i < strokes; ++i) {
    cv::line(scene, {x(rng), y(rng)}, {x(rng), y(rng)}, cv::Scalar::all(grey(rng)), 2);
  }
  return scene;
}

TEST(ShapeScoreTest, TrainingRefusesBadInput) {
  const Training t = Train(40, 200);
  EXPECT_FALSE(TrainShapeModel(cv::Mat(), t.mask).ok());
  EXPECT_FALSE(TrainShapeModel(t.image, cv::Mat(10, 10, CV_8U, cv::Scalar(255))).ok());
  EXPECT_FALSE(TrainShapeModel(t.image, cv::Mat(100, 100, CV_8U, cv::Scalar(0))).ok());
  // A flat image has no edges.
  const cv::Mat flat(100, 100, CV_8UC3, cv::Scalar::all(90));
  EXPECT_FALSE(TrainShapeModel(flat, t.mask).ok());
  absl::StatusOr<ShapeModel> model = TrainShapeModel(t.image, t.mask);
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_GE(model->points.size(), 60u);
  EXPECT_LE(model->points.size(), 160u);
}

TEST(ShapeScoreTest, FindsTheOutlineInClutterAtAnotherScaleAndPolarity) {
  // Trained bright on dark; the scene has it dark on bright, 10 % larger,
  // among clutter.
  const Training t = Train(40, 200);
  absl::StatusOr<ShapeModel> model = TrainShapeModel(t.image, t.mask);
  ASSERT_TRUE(model.ok());
  cv::Mat scene = Clutter(320, 240, 60, 7);
  const cv::Point truth(220, 120);
  cv::rectangle(scene, cv::Rect(truth.x - 40, truth.y - 35, 85, 70), cv::Scalar::all(230),
                cv::FILLED);
  DrawObject(&scene, truth, 1.1, 30);
  const ShapeScene shapes(scene);
  double bx = 0, by = 0;
  // From a hypothesis 12 px off.
  const double at_object = shapes.Score(*model, truth.x - 12, truth.y + 8, &bx, &by);
  EXPECT_GT(at_object, 0.6);
  EXPECT_NEAR(bx, truth.x, 4);
  EXPECT_NEAR(by, truth.y, 4);
  // Anywhere in the clutter the chance correction keeps the score low.
  double worst_clutter = -1;
  for (int y = 40; y <= 200; y += 40) {
    for (int x = 40; x <= 120; x += 40)
      worst_clutter = std::max(worst_clutter, shapes.Score(*model, x, y));
  }
  EXPECT_LT(worst_clutter, 0.5);
  EXPECT_LT(worst_clutter, at_object - 0.2);
}

TEST(ShapeScoreTest, DenseClutterDoesNotMatchEverything) {
  // Without the chance correction a scene full of edges of every
  // orientation would match any model almost everywhere.
  const Training t = Train(40, 200);
  absl::StatusOr<ShapeModel> model = TrainShapeModel(t.image, t.mask);
  ASSERT_TRUE(model.ok());
  const ShapeScene dense(Clutter(200, 200, 600, 3));
  EXPECT_LT(dense.Score(*model, 100, 100), 0.3);
  // An empty scene or model scores -1 or 0, never more.
  const ShapeScene blank(cv::Mat(200, 200, CV_8UC3, cv::Scalar::all(100)));
  EXPECT_LE(blank.Score(*model, 100, 100), 0.0);
  EXPECT_EQ(dense.Score(ShapeModel(), 100, 100), -1.0);
}

}  // namespace
}  // namespace seekmap::vision
