// The object pipeline on the simulated camera's images: an object taught from
// two rendered pictures (without and with it) is found in a wide view from
// elsewhere in the room and verified by SIFT in the zoomed view, as the
// search task will do. Needs the KO8 photographs (skips loudly without).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "daemon/runtime/object_pipeline.h"
#include "daemon/runtime/sim_test_util.h"
#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/object_views.h"
#include "drivers/sim/world.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace seekmap::runtime {
namespace {

namespace sim = drivers::sim;

using testing::ObjectsDir;
using testing::Png;

std::vector<cv::Mat> Textures(const std::string& dir, int n) {
  std::vector<cv::Mat> out;
  for (int i = 1; i <= n; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "/ko8_single/negative/negative_%06d.jpg", 3 * i);
    out.push_back(cv::imread(dir + name, cv::IMREAD_COLOR));
  }
  return out;
}

TEST(SimDetectionTest, ACupTaughtFromTheSimCameraIsFoundAndVerifiedFromElsewhere) {
  const std::string dir = ObjectsDir();
  if (!std::filesystem::exists(dir + "/ko8_views")) {
    GTEST_SKIP() << "\n\n*** SKIPPED: KO8 photographs not found under " << dir
                 << " (set SEEKMAP_DATA) ***\n";
  }
  auto cup = sim::LoadObjectViews(dir + "/ko8_views/train/cup", "cup");
  auto pitcher = sim::LoadObjectViews(dir + "/ko8_views/train/pitcher", "pitcher");
  ASSERT_TRUE(cup.ok() && pitcher.ok());
  const sim::World flat = sim::World::BuiltInFlat();
  const std::vector<cv::Mat> textures = Textures(dir, 16);
  // The cup on the kitchen table, the pitcher on the counter (a distractor).
  const std::vector<sim::PlacedObject> objects = {
      {std::make_shared<sim::ObjectViews>(*cup), 1.7, 2.0, 0.75, 0.0},
      {std::make_shared<sim::ObjectViews>(*pitcher), 1.0, 0.4, 0.9, 0.3}};
  const sim::CameraRenderer scene(flat, sim::World::BuiltInFlatFurniture(), objects, textures);
  const sim::CameraRenderer empty(flat, sim::World::BuiltInFlatFurniture(), {}, textures);

  // Teaching: the user holds the camera on the table, 1 m from the cup,
  // zoomed 2x, and takes a picture without and one with the cup.
  const sim::CameraView teach = sim::LookAt(2.7, 2.0, 1.1, 1.7, 2.0, 0.8, 2.0);
  const cv::Mat background = empty.Render(teach);
  const cv::Mat with_cup = scene.Render(teach);
  const ObjectPipelineOptions options;
  absl::StatusOr<TaughtObject> taught =
      TeachObject("cup", Png(with_cup), Png(background), "", false, options);
  ASSERT_TRUE(taught.ok()) << taught.status();
  ASSERT_TRUE(taught->model.has_value());
  const LoadedObject model = LoadObject(1, "cup", *taught->model);

  // Searching: the robot stands by the kitchen door, 1.8 m from the cup,
  // seeing it from 35 degrees to the side, aimed 15 cm beside it. RFCH is
  // not scale-invariant: the cup is found where it appears about as large
  // as it was taught (zoom 3 here: 160 px across, taught at 150), not in the
  // wide view (54 px at zoom 1, 27 at the detection width). Measured and
  // printed for each zoom; asserted from zoom 3 on (docs/search.md).
  for (const double zoom : {1.0, 1.5, 2.0, 3.0, 3.6}) {
    const sim::CameraView view_pose = sim::LookAt(3.2, 2.9, 1.1, 1.75, 1.85, 0.8, zoom);
    cv::Mat ids;
    const cv::Mat view = scene.Render(view_pose, &ids);
    const cv::Rect truth = cv::boundingRect(ids == 1);
    ASSERT_GT(truth.area(), 100) << "the cup is in the view at zoom " << zoom;
    absl::StatusOr<std::vector<ObjectDetectionResult>> found =
        DetectObjects(view, {model}, false, 5, false, options);
    ASSERT_TRUE(found.ok()) << found.status();
    ASSERT_EQ(found->size(), 1u);
    const ObjectDetectionResult& r = found->front();
    cv::Rect near = truth;
    near -= cv::Point(truth.width, truth.height) / 2;
    near += cv::Size(truth.width, truth.height);
    const bool on_cup = near.contains(cv::Point(r.strongest.x, r.strongest.y));
    // The search's candidates: the rank of the first on the cup.
    absl::StatusOr<std::vector<ObjectDetectionResult>> candidates =
        DetectCandidates(view, {model}, 5, options);
    ASSERT_TRUE(candidates.ok()) << candidates.status();
    int rank = -1;
    const std::vector<vision::Hypothesis>& listed = candidates->front().hypotheses;
    for (size_t i = 0; i < listed.size() && rank < 0; ++i) {
      if (near.contains(cv::Point(listed[i].x, listed[i].y))) rank = static_cast<int>(i) + 1;
    }
    std::cout << "zoom " << zoom << ": cup " << truth.width << " px wide, strongest ("
              << r.strongest.x << ", " << r.strongest.y << ") " << (on_cup ? "on" : "off")
              << " the cup, score " << r.strongest.score << ", threshold " << r.threshold << ", "
              << r.hypotheses.size() << " hypotheses above it, candidate rank "
              << (rank > 0 ? std::to_string(rank) : std::string("none")) << " of " << listed.size()
              << "\n";
    if (zoom >= 3.0) {
      EXPECT_TRUE(on_cup) << "zoom " << zoom << ": the cup is at " << truth;
    }
  }

  // Zoomed 4x on the cup, SIFT recognises it.
  const sim::CameraView zoomed = sim::LookAt(3.2, 2.9, 1.1, 1.7, 2.0, 0.8, 4.0);
  const cv::Mat close = scene.Render(zoomed);
  ASSERT_TRUE(model.sift.has_value());
  absl::StatusOr<vision::SiftVerification> verified =
      vision::VerifySift(*model.sift, close, std::nullopt, options.sift);
  ASSERT_TRUE(verified.ok()) << verified.status();
  EXPECT_TRUE(verified->recognised) << verified->matches << " of " << verified->required_matches;
  // Zoomed on the pitcher instead, it does not.
  const sim::CameraView other = sim::LookAt(3.2, 2.9, 1.1, 1.0, 0.4, 1.0, 4.0);
  absl::StatusOr<vision::SiftVerification> rejected =
      vision::VerifySift(*model.sift, scene.Render(other), std::nullopt, options.sift);
  ASSERT_TRUE(rejected.ok());
  EXPECT_FALSE(rejected->recognised) << rejected->matches << " of " << rejected->required_matches;
}

}  // namespace
}  // namespace seekmap::runtime
