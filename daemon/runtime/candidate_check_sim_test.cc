// The search's zoom-and-check on the simulated camera (label eval): how
// often CheckCandidate recognises a taught KO8 object in the zoomed view of
// a candidate that shows it, and how often it accepts one that does not.
// Four objects are taught from two rendered pictures each on the kitchen
// table; per seeded trial all eight KO8 objects stand on random furniture
// tops of the built-in flat (the four untaught as distractors). For each
// taught object a camera 1-3.5 m away on free floor (any side) takes a
// detection view at zoom 2 near it, DetectCandidates gives the 3 strongest
// maxima of every taught object, and each candidate is zoomed on (the zoom
// from the range a laser would measure along its bearing, which hits the
// furniture's front, not the object) and checked. Prints the tally per
// object; asserts at most 1 % of the others accepted (the target is
// none; measured 0/227 with seed 7, 2/322 with seed 11: docs/search.md) and
// at least 40 % of those showing it recognised.
// STUDY_SEED, STUDY_TRIALS (default 7 and 6) and STUDY_CSV (one line per
// candidate) change the run. Needs the KO8 photographs (skips loudly).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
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

struct Tally {
  int shown = 0, recognised = 0, others = 0, false_positives = 0;
};

// The search's own path at one view: candidates of every taught object in
// a detection view at zoom 2 aimed near the object, each zoomed on (zoom from
// the range the laser would give along its bearing), cues measured with the
// model at detection widths 320, 480 and 640 (the object 1, 1.5, 2 times
// larger than at 320). Prints one CSV line per candidate and width.
TEST(CandidateCheckSimTest, ZoomedCandidatesOfTaughtObjectsAmongDistractors) {
  const std::string dir = ObjectsDir();
  if (!std::filesystem::exists(dir + "/ko8_views")) {
    GTEST_SKIP() << "\n\n*** SKIPPED: KO8 photographs not found under " << dir << " ***\n";
  }
  const std::vector<std::string> names = {"cup",      "pitcher",  "saucepan", "thermos",
                                          "colander", "scissors", "shaker",   "bakingpan"};
  std::vector<std::shared_ptr<sim::ObjectViews>> views;
  for (const std::string& n : names) {
    auto v = sim::LoadObjectViews(dir + "/ko8_views/train/" + n, n);
    ASSERT_TRUE(v.ok()) << v.status();
    views.push_back(std::make_shared<sim::ObjectViews>(*v));
  }
  std::vector<cv::Mat> textures;
  for (int i = 1; i <= 24; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "/ko8_single/negative/negative_%06d.jpg", 3 * i);
    textures.push_back(cv::imread(dir + name, cv::IMREAD_COLOR));
  }
  const sim::World flat = sim::World::BuiltInFlat();
  const std::vector<sim::Furniture> furniture = sim::World::BuiltInFlatFurniture();
  const ObjectPipelineOptions options;
  const int taught = 4;
  std::vector<LoadedObject> models;
  for (int i = 0; i < taught; ++i) {
    const sim::CameraRenderer scene(flat, furniture, {{views[i], 1.7, 2.0, 0.75, 0.0}}, textures);
    const sim::CameraRenderer empty(flat, furniture, {}, textures);
    const sim::CameraView teach = sim::LookAt(2.7, 2.0, 1.1, 1.7, 2.0, 0.8, 2.0);
    auto t = TeachObject(names[i], Png(scene.Render(teach)), Png(empty.Render(teach)), "", false,
                         options);
    ASSERT_TRUE(t.ok()) << t.status();
    models.push_back(LoadObject(i + 1, names[i], *t->model));
  }
  std::vector<const sim::Furniture*> tops;
  for (const sim::Furniture& f : furniture) {
    if (f.height_m > 0.3 && f.height_m < 1.2 && f.x1_m - f.x0_m > 0.3 && f.y1_m - f.y0_m > 0.3)
      tops.push_back(&f);
  }
  std::mt19937_64 rng(std::getenv("STUDY_SEED") ? std::atoi(std::getenv("STUDY_SEED")) : 7);
  std::uniform_real_distribution<double> u(0, 1);
  const int trials = std::getenv("STUDY_TRIALS") ? std::atoi(std::getenv("STUDY_TRIALS")) : 6;
  const double f2 = 320.0 * 2 / std::tan(47.5 * M_PI / 360.0);  // focal at zoom 2
  std::map<std::string, Tally> tally;
  for (int trial = 0; trial < trials; ++trial) {
    std::vector<sim::PlacedObject> placed;
    for (size_t i = 0; i < views.size(); ++i) {
      const sim::Furniture& f = *tops[rng() % tops.size()];
      placed.push_back({views[i], f.x0_m + 0.12 + u(rng) * (f.x1_m - f.x0_m - 0.24),
                        f.y0_m + 0.12 + u(rng) * (f.y1_m - f.y0_m - 0.24), f.height_m,
                        u(rng) * 2 * M_PI});
    }
    const sim::CameraRenderer scene(flat, furniture, placed, textures);
    for (int m = 0; m < taught; ++m) {
      const sim::PlacedObject& o = placed[m];
      for (int attempt = 0; attempt < 200; ++attempt) {
        const double r = 1.0 + 2.5 * u(rng), a = u(rng) * 2 * M_PI;
        const double cx = o.x_m + r * std::cos(a), cy = o.y_m + r * std::sin(a);
        if (flat.ClearanceAtM(cx, cy) < 0.3) continue;
        sim::CameraView v = sim::LookAt(cx, cy, 1.1, o.x_m, o.y_m, o.z_m, 2.0);
        v.yaw_rad += (u(rng) - 0.5) * 0.3;
        v.tilt_rad = -0.2;
        cv::Mat ids;
        cv::Mat img = scene.Render(v, &ids);
        if (cv::countNonZero(ids == m + 1) < 200) continue;
        sim::ApplyCameraEffects(0, 2, rng(), &img);
        auto cands = DetectCandidates(img, models, 3, options);
        ASSERT_TRUE(cands.ok());
        for (const ObjectDetectionResult& c : *cands) {
          const int k = static_cast<int>(c.object_id) - 1;
          for (const vision::Hypothesis& h : c.hypotheses) {
            const double pan = v.yaw_rad + std::atan((320 - h.x) / f2);
            const double tilt = v.tilt_rad + std::atan((240 - h.y) / f2);
            double range = flat.CastRay(cx, cy, pan, 8.0);
            const double zoom = std::clamp(range / 0.45, 1.0, 16.0);
            sim::CameraView zv = v;
            zv.yaw_rad = pan;
            zv.tilt_rad = tilt;
            zv.horizontal_fov_rad = 2.0 * std::atan(std::tan(47.5 * M_PI / 360.0) / zoom);
            cv::Mat zids;
            cv::Mat zimg = scene.Render(zv, &zids);
            sim::ApplyCameraEffects(0, 2, rng(), &zimg);
            auto check = CheckCandidate(zimg, models[k], CandidateCheckOptions(), options);
            ASSERT_TRUE(check.ok()) << check.status();
            // The object is in the zoomed view when at least 400 of its pixels are.
            const bool shown = cv::countNonZero(zids == k + 1) >= 400;
            Tally& t = tally[names[k]];
            (shown ? t.shown : t.others) += 1;
            (shown ? t.recognised : t.false_positives) += check->recognised ? 1 : 0;
            if (std::getenv("STUDY_CSV") != nullptr) {
              std::cout << absl::StrFormat(
                  "CHK,%d,%s,%d,%.2f,%.2f,%.3f,%.2f,%d,%d\n", trial, names[k], shown ? 1 : 0, range,
                  zoom, check->score, check->scale, check->sift_matches, check->recognised ? 1 : 0);
            }
          }
        }
        break;
      }
    }
  }
  Tally all;
  for (const auto& [name, t] : tally) {
    std::cout << absl::StrFormat(
        "%-9s candidates showing it %3d, recognised %3d; others %3d, accepted %d\n", name, t.shown,
        t.recognised, t.others, t.false_positives);
    all.shown += t.shown;
    all.recognised += t.recognised;
    all.others += t.others;
    all.false_positives += t.false_positives;
  }
  std::cout << absl::StrFormat(
      "all       candidates showing it %3d, recognised %3d (%.0f %%); others "
      "%3d, accepted %d\n",
      all.shown, all.recognised, 100.0 * all.recognised / std::max(1, all.shown), all.others,
      all.false_positives);
  ASSERT_GT(all.shown, 20) << "too few candidates showed the objects to measure";
  EXPECT_LE(all.false_positives, 0.01 * all.others);
  EXPECT_GE(all.recognised, 0.4 * all.shown);
}

}  // namespace
}  // namespace seekmap::runtime
