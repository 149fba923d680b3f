// Regression of the navigation-graph room segmentation on three small IPA
// floor plans (label eval: needs the data set, a few seconds in Release).
// Bounds are a little below what was measured when they were set (see the
// commit that changed them); the full evaluation is
// tools/eval/rooms_eval_all.sh.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "core/rooms/room_labels.h"
#include "core/rooms/segmentation_metric.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "tools/eval/rooms_command.h"

namespace seekmap::eval {
namespace {

std::string DataRoot() {
  const char* env = std::getenv("SEEKMAP_DATA");
  return env != nullptr && env[0] != '\0' ? env : SEEKMAP_DATA_DEFAULT;
}

struct Case {
  const char* map;
  bool map_cues;
  double min_precision;
  double min_recall;
};

class RoomsEvalTest : public testing::TestWithParam<Case> {};

TEST_P(RoomsEvalTest, ScoresAboveTheBound) {
  const Case& c = GetParam();
  const std::string dir = DataRoot() + "/rooms/ipa/maps";
  const std::string map = dir + "/" + c.map + ".png";
  std::string base = c.map;
  if (const size_t f = base.find("_furnitures"); f != std::string::npos) base.resize(f);
  const std::string gt_path = dir + "/" + base + "_gt_segmentation.png";
  if (!std::filesystem::exists(map) || !std::filesystem::exists(gt_path)) {
    GTEST_SKIP() << "SKIPPED: IPA room data not found at " << dir << " (set SEEKMAP_DATA)";
  }
  SimulatedRoomsOptions options;
  options.map_path = map;
  options.map_cues = c.map_cues;
  absl::StatusOr<SimulatedRoomsResult> result = RunSimulatedRooms(options);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_TRUE(result->tour_finished);

  cv::Mat gt_grey = cv::imread(gt_path, cv::IMREAD_GRAYSCALE);
  rooms::IpaGroundTruthOptions gt_options;
  gt_options.max_dropped_room_area_px = 0;  // as rooms-score: the metric drops them
  absl::StatusOr<cv::Mat> gt = rooms::RoomsFromIpaGroundTruth(gt_grey, gt_options);
  ASSERT_TRUE(gt.ok()) << gt.status();
  absl::StatusOr<cv::Mat> labels = rooms::LabelsFromGreyImage(result->labels);
  ASSERT_TRUE(labels.ok()) << labels.status();
  absl::StatusOr<rooms::SegmentationScores> scores = rooms::ScoreSegmentation(*labels, *gt);
  ASSERT_TRUE(scores.ok()) << scores.status();
  std::cout << "[rooms] " << c.map << (c.map_cues ? " (graph + map cues)" : " (graph only)")
            << ": precision " << 100.0 * scores->precision_mean << " %, recall "
            << 100.0 * scores->recall_mean << " %, rooms " << result->rooms << ", doors "
            << result->doors << ", wall " << result->wall_s << " s\n";
  EXPECT_GE(scores->precision_mean, c.min_precision);
  EXPECT_GE(scores->recall_mean, c.min_recall);
}

INSTANTIATE_TEST_SUITE_P(Ipa, RoomsEvalTest,
                         // Measured (seed 1, Release): lab_ipa 87.7 / 95.6 %
                         // (89.3 before unreached slivers under 0.25 m wide
                         // stopped being rooms),
                         // Freiburg52 94.2 / 99.98 %, lab_c furnished
                         // 93.3 / 94.0 %, lab_c seed only 89.4 / 99.95 %,
                         // office_i furnished 99.0 / 93.2 % (99.3 / 88.5 % with
                         // --min-long-wall 0).
                         testing::Values(Case{"lab_ipa", true, 0.87, 0.93},
                                         Case{"Freiburg52_scan", true, 0.92, 0.98},
                                         Case{"lab_c_scan_furnitures", true, 0.90, 0.92},
                                         Case{"lab_c_scan", false, 0.87, 0.98},
                                         Case{"office_i_furnitures", true, 0.97, 0.91}),
                         [](const testing::TestParamInfo<Case>& info) {
                           return std::string(info.param.map) +
                                  (info.param.map_cues ? "_combined" : "_seed_only");
                         });

// Real cluttered SLAM maps with broken walls (ROSE2 dev set), scored as
// `seekmap-eval rooms-score --format rose2` does. Measured (seed 1,
// Release), precision / recall mean %: map15 94.3 / 92.8 (94.6 / 91.9 with
// --open-pieces; 97.2 / 89.7 with that and --open-merge 0; 88.7 / 89.7 also
// without the clearance rule for unreached space, whose laser-beam fans
// outside the building scored 0 precision); freiburg_building79 96.6 / 90.7
// (96.8 / 87.1 with --open-pieces, 97.9 / 82.5 with that and --open-merge
// 0). Both recall bounds fail with --open-pieces and without the open-border
// merge, map15's precision bound without the clearance rule.
struct Rose2Case {
  const char* map;
  double min_precision;
  double min_recall;
};

class RoomsEvalRose2Test : public testing::TestWithParam<Rose2Case> {};

TEST_P(RoomsEvalRose2Test, ScoresAboveTheBound) {
  const Rose2Case& c = GetParam();
  const std::string dir = DataRoot() + "/rooms/rose2_dev/full/" + c.map;
  if (!std::filesystem::exists(dir + "/input_binary.png")) {
    GTEST_SKIP() << "SKIPPED: ROSE2 room data not found at " << dir << " (set SEEKMAP_DATA)";
  }
  SimulatedRoomsOptions options;
  options.map_path = dir + "/input_binary.png";
  absl::StatusOr<SimulatedRoomsResult> result = RunSimulatedRooms(options);
  ASSERT_TRUE(result.ok()) << result.status();
  cv::Mat colour = cv::imread(dir + "/gt_colored.png", cv::IMREAD_COLOR);
  absl::StatusOr<cv::Mat> gt = rooms::LabelsFromColorImage(colour, 200);
  ASSERT_TRUE(gt.ok()) << gt.status();
  absl::StatusOr<cv::Mat> labels = rooms::LabelsFromGreyImage(result->labels);
  ASSERT_TRUE(labels.ok()) << labels.status();
  rooms::SegmentationMetricOptions metric;
  metric.max_dropped_segment_area_px = 0;  // as rooms-score --format rose2
  absl::StatusOr<rooms::SegmentationScores> scores = rooms::ScoreSegmentation(*labels, *gt, metric);
  ASSERT_TRUE(scores.ok()) << scores.status();
  std::cout << "[rooms] rose2 " << c.map << " (graph + map cues): precision "
            << 100.0 * scores->precision_mean << " %, recall " << 100.0 * scores->recall_mean
            << " %, wall gap cuts " << result->wall_gap_cuts << "\n";
  EXPECT_GE(scores->precision_mean, c.min_precision);
  EXPECT_GE(scores->recall_mean, c.min_recall);
}

INSTANTIATE_TEST_SUITE_P(Rose2, RoomsEvalRose2Test,
                         testing::Values(Rose2Case{"map15", 0.94, 0.925},
                                         Rose2Case{"freiburg_building79", 0.965, 0.90}),
                         [](const testing::TestParamInfo<Rose2Case>& info) {
                           return std::string(info.param.map);
                         });

}  // namespace
}  // namespace seekmap::eval
