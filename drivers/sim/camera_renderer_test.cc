#include "drivers/sim/camera_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <vector>

#include "drivers/sim/object_views.h"
#include "drivers/sim/world.h"
#include "opencv2/core.hpp"
#include "opencv2/imgproc.hpp"

namespace seekmap::drivers::sim {
namespace {

// A 6 x 4 m room (0.05 m cells) with 0.1 m walls.
World Room() {
  const int w = 120, h = 80;
  std::vector<uint8_t> occupied(w * h, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (x < 2 || y < 2 || x >= w - 2 || y >= h - 2) occupied[y * w + x] = 1;
    }
  }
  return World("room", w, h, 0.05, std::move(occupied));
}

// A 20 x 20 cm red square seen from every side.
std::shared_ptr<ObjectViews> RedSquare() {
  auto views = std::make_shared<ObjectViews>();
  views->name = "square";
  views->width_m = views->length_m = views->height_m = 0.2;
  ObjectView v;
  v.bgra = cv::Mat(100, 100, CV_8UC4, cv::Scalar(0, 0, 255, 255));
  v.width_m = v.height_m = 0.2;
  views->views.push_back(v);
  return views;
}

int CountIds(const cv::Mat& ids, int id) { return cv::countNonZero(ids == id); }

TEST(CameraRendererTest, AnObjectAppearsWhereThePinholeProjectsItAtItsRealSize) {
  const World room = Room();
  // The square stands on the floor 2 m ahead of the camera (x = 3 m).
  CameraRenderer renderer(room, {}, {{RedSquare(), 3.0, 2.0, 0.0, 0.0}}, {});
  CameraView view;
  view.x_m = 1.0;
  view.y_m = 2.0;
  view.z_m = 0.1;  // level with the square's centre
  view.horizontal_fov_rad = 60.0 * M_PI / 180.0;
  cv::Mat ids;
  const cv::Mat image = renderer.Render(view, &ids);
  ASSERT_EQ(image.size(), cv::Size(640, 480));
  const cv::Rect box = cv::boundingRect(ids == 1);
  const double focal = 320.0 / std::tan(30.0 * M_PI / 180.0);
  const double expected = focal * 0.2 / 2.0;  // pixels across
  EXPECT_NEAR(box.width, expected, 2.0);
  EXPECT_NEAR(box.height, expected, 2.0);
  EXPECT_NEAR(box.x + box.width / 2.0, 320.0, 1.5);
  EXPECT_NEAR(box.y + box.height / 2.0, 240.0, 1.5);
  const cv::Vec3b centre = image.at<cv::Vec3b>(240, 320);
  EXPECT_EQ(centre, cv::Vec3b(0, 0, 255));

  // Turned right by 20 degrees the square moves left in the image by
  // focal * tan(20 deg).
  view.yaw_rad = -20.0 * M_PI / 180.0;
  renderer.Render(view, &ids);
  const cv::Rect turned = cv::boundingRect(ids == 1);
  EXPECT_NEAR(turned.x + turned.width / 2.0, 320.0 - focal * std::tan(20.0 * M_PI / 180.0), 3.0);
  // Tilted down by 10 degrees it moves up.
  view.yaw_rad = 0.0;
  view.tilt_rad = -10.0 * M_PI / 180.0;
  renderer.Render(view, &ids);
  const cv::Rect tilted = cv::boundingRect(ids == 1);
  EXPECT_NEAR(tilted.y + tilted.height / 2.0, 240.0 - focal * std::tan(10.0 * M_PI / 180.0), 3.0);
}

TEST(CameraRendererTest, WallsAndFurnitureHideObjectsBehindThem) {
  World room = Room();
  // A wall across the room at x = 2.5 m with the square behind it.
  std::vector<uint8_t> cells(120 * 80, 0);
  for (int y = 0; y < 80; ++y) {
    for (int x = 0; x < 120; ++x) cells[y * 120 + x] = room.IsOccupied(x, y) || x == 50;
  }
  const World walled("walled", 120, 80, 0.05, std::move(cells));
  CameraView view;
  view.x_m = 1.0;
  view.y_m = 2.0;
  view.z_m = 0.1;
  cv::Mat ids;
  CameraRenderer behind_wall(walled, {}, {{RedSquare(), 3.0, 2.0, 0.0, 0.0}}, {});
  behind_wall.Render(view, &ids);
  EXPECT_EQ(CountIds(ids, 1), 0);

  // A table 0.5 m high between the camera and the square hides its lower
  // part, not its upper part seen over the table's top.
  const std::vector<Furniture> table = {{"table", 1.8, 1.5, 2.2, 2.5, 0.12}};
  const World furnished = room.Furnished(table);
  CameraRenderer behind_table(furnished, table, {{RedSquare(), 3.0, 2.0, 0.0, 0.0}}, {});
  behind_table.Render(view, &ids);
  const cv::Rect seen = cv::boundingRect(ids == 1);
  CameraRenderer open(room, {}, {{RedSquare(), 3.0, 2.0, 0.0, 0.0}}, {});
  cv::Mat all;
  open.Render(view, &all);
  const cv::Rect whole = cv::boundingRect(all == 1);
  EXPECT_GT(CountIds(ids, 1), 0);
  EXPECT_LT(CountIds(ids, 1), CountIds(all, 1));
  EXPECT_EQ(seen.y, whole.y);  // the top is visible
  EXPECT_LT(seen.y + seen.height, whole.y + whole.height);

  // Hidden, it is not seen (the picture without it, for teaching).
  behind_table.Render(view, &ids, 0);
  EXPECT_EQ(CountIds(ids, 1), 0);

  // An object standing on the table is seen on it.
  CameraRenderer on_table(furnished, table, {{RedSquare(), 2.0, 2.0, 0.12, 0.0}}, {});
  on_table.Render(view, &ids);
  EXPECT_GT(CountIds(ids, 1), 100);
}

TEST(CameraRendererTest, SurfacesDifferAndRenderingRepeats) {
  const World flat = World::BuiltInFlat();
  CameraRenderer renderer(flat, World::BuiltInFlatFurniture(), {}, {});
  CameraView view;
  view.x_m = 5.0;
  view.y_m = 4.2;
  view.z_m = 1.1;
  view.yaw_rad = -M_PI / 2;
  view.tilt_rad = -0.2;
  const cv::Mat a = renderer.Render(view);
  const cv::Mat b = renderer.Render(view);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 20.0) << "a flat image";
}

TEST(CameraEffectsTest, BlurSmoothsAndNoiseIsSeeded) {
  cv::Mat edge(100, 100, CV_8UC3, cv::Scalar(0, 0, 0));
  edge(cv::Rect(50, 0, 50, 100)).setTo(cv::Scalar(255, 255, 255));
  cv::Mat blurred = edge.clone();
  ApplyCameraEffects(3.0, 0.0, 1, &blurred);
  EXPECT_GT(blurred.at<cv::Vec3b>(50, 49)[0], 40);
  EXPECT_LT(blurred.at<cv::Vec3b>(50, 50)[0], 215);
  cv::Mat n1 = edge.clone(), n2 = edge.clone(), n3 = edge.clone();
  ApplyCameraEffects(0.0, 4.0, 7, &n1);
  ApplyCameraEffects(0.0, 4.0, 7, &n2);
  ApplyCameraEffects(0.0, 4.0, 8, &n3);
  EXPECT_EQ(cv::norm(n1, n2, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(n1, n3, cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(n1, edge, cv::NORM_L1), 0.0);
}

std::string ViewsDir() {
  const char* env = std::getenv("SEEKMAP_DATA");
  const std::filesystem::path data = env != nullptr ? env : SEEKMAP_DATA_DEFAULT;
  return (data / "objects" / "ko8_views" / "train").string();
}

TEST(ObjectViewsTest, Ko8ViewsAreCalibratedFromTheBoard) {
  const std::string dir = ViewsDir();
  if (!std::filesystem::exists(dir)) {
    GTEST_SKIP() << "\n\n*** SKIPPED: KO8 views not found at " << dir
                 << " (set SEEKMAP_DATA) ***\n";
  }
  absl::StatusOr<ObjectViews> cup = LoadObjectViews(dir + "/cup", "cup");
  ASSERT_TRUE(cup.ok()) << cup.status();
  EXPECT_GE(cup->views.size(), 20u);
  EXPECT_NEAR(cup->height_m, 0.11, 1e-9);
  double lo = 1e9, hi = -1e9;
  for (const ObjectView& v : cup->views) {
    lo = std::min(lo, v.azimuth_rad);
    hi = std::max(hi, v.azimuth_rad);
    // The crop at the photograph's scale: the cup is 9.5 cm wide (13.5 cm
    // with the handle) and 11 cm high, seen from 40-70 degrees up.
    EXPECT_GT(v.width_m, 0.07) << v.file;
    EXPECT_LT(v.width_m, 0.2) << v.file;
    EXPECT_GT(v.height_m, 0.08) << v.file;
    EXPECT_LT(v.height_m, 0.2) << v.file;
    EXPECT_GT(v.elevation_rad, 0.5) << v.file;
    EXPECT_LT(v.elevation_rad, 1.3) << v.file;
    EXPECT_EQ(v.bgra.type(), CV_8UC4);
  }
  EXPECT_LT(lo, -0.3);  // about +-30 degrees around the front
  EXPECT_GT(hi, 0.3);
  EXPECT_EQ(&cup->Closest(-1.5), &cup->Closest(lo - 0.01));

  absl::StatusOr<ObjectViews> missing = LoadObjectViews(dir + "/cup", "teapot");
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("teapot.info"), std::string::npos);
}

}  // namespace
}  // namespace seekmap::drivers::sim
