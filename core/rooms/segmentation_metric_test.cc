// Unit tests of ScoreSegmentation and the label conversions on small
// synthetic images with hand-computed values, plus real-data checks: the
// evaluator check values of datasets.md section 3 on the ROSE2 dev maps and
// sanity cases on an IPA map. Real-data tests skip (loudly) when the data is
// absent. Data root: $SEEKMAP_DATA, else the compile definition
// SEEKMAP_DATA_DEFAULT; files under <root>/rooms/.

#include "core/rooms/segmentation_metric.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/rooms/room_labels.h"
#include "gtest/gtest.h"
#include "opencv2/core.hpp"
#include "opencv2/imgcodecs.hpp"

namespace seekmap::rooms {
namespace {

// Options that keep every label, for images too small for the 100 px rule.
SegmentationMetricOptions KeepAll() {
  SegmentationMetricOptions options;
  options.max_dropped_segment_area_px = 0;
  options.max_dropped_room_area_px = 0;
  return options;
}

cv::Mat Labels(int rows, int cols, int32_t value = 0) {
  return cv::Mat(rows, cols, CV_32SC1, cv::Scalar(value));
}

void Fill(cv::Mat& m, int x0, int x1, int32_t value) {  // columns [x0, x1)
  m.colRange(x0, x1).setTo(cv::Scalar(value));
}

TEST(ScoreSegmentationTest, IdenticalLabellingIsPerfect) {
  cv::Mat gt = Labels(20, 20);
  Fill(gt, 0, 10, 1);
  Fill(gt, 10, 20, 2);
  cv::Mat seg = gt * 7;  // different label values, same partition
  const absl::StatusOr<SegmentationScores> s = ScoreSegmentation(seg, gt, KeepAll());
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_DOUBLE_EQ(s->precision_mean, 1.0);
  EXPECT_DOUBLE_EQ(s->precision_pooled, 1.0);
  EXPECT_DOUBLE_EQ(s->recall_mean, 1.0);
  EXPECT_DOUBLE_EQ(s->recall_pooled, 1.0);
  ASSERT_EQ(s->segments.size(), 2u);
  EXPECT_EQ(s->segments[0].label, 7);
  EXPECT_EQ(s->segments[0].best_label, 1);
  EXPECT_EQ(s->segments[1].best_label, 2);
}

TEST(ScoreSegmentationTest, HandComputedOverlaps) {
  // GT: room 1 = columns 0..9 (200 px), room 2 = columns 10..19 (200 px).
  // Found: A = columns 0..14 (300 px), B = columns 15..19 (100 px).
  // overlap(A,1) = 200, overlap(A,2) = 100, overlap(B,2) = 100.
  cv::Mat gt = Labels(20, 20);
  Fill(gt, 0, 10, 1);
  Fill(gt, 10, 20, 2);
  cv::Mat seg = Labels(20, 20);
  Fill(seg, 0, 15, 5);
  Fill(seg, 15, 20, 9);
  const absl::StatusOr<SegmentationScores> s = ScoreSegmentation(seg, gt, KeepAll());
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_DOUBLE_EQ(s->precision_mean, (200.0 / 300.0 + 100.0 / 100.0) / 2.0);
  EXPECT_DOUBLE_EQ(s->precision_pooled, (200.0 + 100.0) / (300.0 + 100.0));
  EXPECT_DOUBLE_EQ(s->recall_mean, (200.0 / 200.0 + 100.0 / 200.0) / 2.0);
  EXPECT_DOUBLE_EQ(s->recall_pooled, (200.0 + 100.0) / 400.0);
  // Room 2 ties between A (100) and B (100): the smaller label is reported.
  ASSERT_EQ(s->rooms.size(), 2u);
  EXPECT_EQ(s->rooms[1].best_label, 5);
  EXPECT_EQ(s->rooms[1].overlap_px, 100);
}

TEST(ScoreSegmentationTest, SegmentAreaCountsPixelsOutsideEveryRoom) {
  // GT: one room, columns 0..9 of 10 rows (100 px); columns 10..19 are wall.
  // Found: one segment over everything (200 px): precision 1/2, recall 1.
  cv::Mat gt = Labels(10, 20);
  Fill(gt, 0, 10, 1);
  const cv::Mat seg = Labels(10, 20, 3);
  const absl::StatusOr<SegmentationScores> s = ScoreSegmentation(seg, gt, KeepAll());
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_DOUBLE_EQ(s->precision_mean, 0.5);
  EXPECT_DOUBLE_EQ(s->precision_pooled, 0.5);
  EXPECT_DOUBLE_EQ(s->recall_mean, 1.0);
  EXPECT_DOUBLE_EQ(s->recall_pooled, 1.0);
}

TEST(ScoreSegmentationTest, DropsLabelsOfAtMost100PixelsByDefault) {
  // 30 x 30 image. GT: room 1 = columns 0..19 (600 px); room 2 = columns
  // 20..29 of rows 0..9 (100 px: dropped); the rest 0.
  cv::Mat gt = Labels(30, 30);
  gt(cv::Rect(0, 0, 20, 30)).setTo(cv::Scalar(1));
  gt(cv::Rect(20, 0, 10, 10)).setTo(cv::Scalar(2));
  // Found: segment 1 = columns 0..19 but pixel (29,19) (599 px); segment 2 =
  // the dropped room's 10 x 10 plus pixel (29,19) (101 px: kept; overlaps
  // only room 1, by 1 px); segment 3 = 100 px elsewhere (dropped).
  cv::Mat seg = Labels(30, 30);
  seg(cv::Rect(0, 0, 20, 30)).setTo(cv::Scalar(1));
  seg(cv::Rect(20, 0, 10, 10)).setTo(cv::Scalar(2));
  seg.at<int32_t>(29, 19) = 2;
  seg(cv::Rect(20, 10, 10, 10)).setTo(cv::Scalar(3));
  const absl::StatusOr<SegmentationScores> s = ScoreSegmentation(seg, gt);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->segments.size(), 2u);
  EXPECT_EQ(s->dropped_segments, 1);
  EXPECT_EQ(s->rooms.size(), 1u);
  EXPECT_EQ(s->dropped_rooms, 1);
  EXPECT_DOUBLE_EQ(s->precision_mean, (599.0 / 599.0 + 1.0 / 101.0) / 2.0);
  EXPECT_DOUBLE_EQ(s->precision_pooled, (599.0 + 1.0) / (599.0 + 101.0));
  EXPECT_DOUBLE_EQ(s->recall_mean, 599.0 / 600.0);
  EXPECT_DOUBLE_EQ(s->recall_pooled, 599.0 / 600.0);
}

TEST(ScoreSegmentationTest, SegmentOverlappingNoRoomScoresZeroButCounts) {
  cv::Mat gt = Labels(10, 20);
  Fill(gt, 0, 10, 1);
  cv::Mat seg = Labels(10, 20);
  Fill(seg, 0, 10, 1);
  Fill(seg, 10, 20, 2);  // entirely outside the room
  const absl::StatusOr<SegmentationScores> s = ScoreSegmentation(seg, gt, KeepAll());
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_DOUBLE_EQ(s->precision_mean, 0.5);
  EXPECT_DOUBLE_EQ(s->precision_pooled, 0.5);
  EXPECT_EQ(s->segments[1].best_label, 0);
  EXPECT_EQ(s->segments[1].overlap_px, 0);
}

TEST(ScoreSegmentationTest, NoSegmentGivesNanPrecisionAndZeroRecall) {
  cv::Mat gt = Labels(10, 10, 4);
  const absl::StatusOr<SegmentationScores> s = ScoreSegmentation(Labels(10, 10), gt, KeepAll());
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_TRUE(std::isnan(s->precision_mean));
  EXPECT_TRUE(std::isnan(s->precision_pooled));
  EXPECT_DOUBLE_EQ(s->recall_mean, 0.0);
  EXPECT_DOUBLE_EQ(s->recall_pooled, 0.0);
}

TEST(ScoreSegmentationTest, RejectsBadInput) {
  const cv::Mat ok = Labels(10, 10, 1);
  EXPECT_EQ(ScoreSegmentation(Labels(10, 11, 1), ok).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ScoreSegmentation(cv::Mat(10, 10, CV_8UC1, cv::Scalar(1)), ok).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ScoreSegmentation(ok, cv::Mat()).status().code(), absl::StatusCode::kInvalidArgument);
  // No GT room survives the 100 px rule.
  EXPECT_EQ(ScoreSegmentation(ok, ok).status().code(), absl::StatusCode::kFailedPrecondition);
  SegmentationMetricOptions bad;
  bad.max_dropped_room_area_px = -1;
  const absl::Status status = ScoreSegmentation(ok, ok, bad).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("max_dropped_room_area_px"), absl::string_view::npos);
}

TEST(RoomsFromIpaGroundTruthTest, EightConnectedFreeComponentsAboveMinimumArea) {
  // 12 x 24 grey image, all occupied (0) except:
  //   block A: rows 0..5, cols 0..9 (60 px) of 255, touching block B only
  //   diagonally at (5,9)-(6,10): 8-connected into one room of 120 px;
  //   block B: rows 6..11, cols 10..19 (60 px) of 250 (free at >= 250);
  //   block C: rows 0..3, cols 20..23 (16 px) of 255: dropped (<= 100).
  cv::Mat grey(12, 24, CV_8UC1, cv::Scalar(0));
  grey(cv::Rect(0, 0, 10, 6)).setTo(cv::Scalar(255));
  grey(cv::Rect(10, 6, 10, 6)).setTo(cv::Scalar(250));
  grey(cv::Rect(20, 0, 4, 4)).setTo(cv::Scalar(255));
  absl::StatusOr<cv::Mat> rooms = RoomsFromIpaGroundTruth(grey);
  ASSERT_TRUE(rooms.ok()) << rooms.status();
  ASSERT_EQ(rooms->type(), CV_32SC1);
  EXPECT_EQ(rooms->at<int32_t>(0, 0), 1);
  EXPECT_EQ(rooms->at<int32_t>(11, 19), 1);
  EXPECT_EQ(rooms->at<int32_t>(0, 23), 0);
  EXPECT_EQ(cv::countNonZero(*rooms), 120);
  // IPA's own threshold (> 250) leaves block B occupied: block A alone has
  // 60 px and is dropped -> no room at all.
  IpaGroundTruthOptions ipa_code;
  ipa_code.free_min_grey = 251;
  rooms = RoomsFromIpaGroundTruth(grey, ipa_code);
  ASSERT_TRUE(rooms.ok()) << rooms.status();
  EXPECT_EQ(cv::countNonZero(*rooms), 0);
  EXPECT_EQ(RoomsFromIpaGroundTruth(cv::Mat(4, 4, CV_8UC3)).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(LabelsFromColorImageTest, OneLabelPerColourBlackIsNoneSmallColoursDropped) {
  cv::Mat color(4, 6, CV_8UC3, cv::Scalar(0, 0, 0));
  color(cv::Rect(0, 0, 3, 4)).setTo(cv::Scalar(10, 20, 30));  // 12 px
  color(cv::Rect(3, 0, 3, 2)).setTo(cv::Scalar(30, 20, 10));  // 6 px
  color.at<cv::Vec3b>(3, 5) = cv::Vec3b(10, 20, 30);          // same colour, apart
  color.at<cv::Vec3b>(2, 5) = cv::Vec3b(1, 1, 1);             // 1 px colour
  absl::StatusOr<cv::Mat> labels = LabelsFromColorImage(color, 1);
  ASSERT_TRUE(labels.ok()) << labels.status();
  EXPECT_EQ(labels->at<int32_t>(0, 0), 1);
  EXPECT_EQ(labels->at<int32_t>(3, 5), 1);  // not connected, same segment
  EXPECT_EQ(labels->at<int32_t>(0, 3), 2);
  EXPECT_EQ(labels->at<int32_t>(2, 5), 0);  // dropped
  EXPECT_EQ(labels->at<int32_t>(3, 3), 0);  // black
  labels = LabelsFromColorImage(color, 0);
  ASSERT_TRUE(labels.ok());
  EXPECT_EQ(labels->at<int32_t>(2, 5), 3);
}

TEST(LabelsFromImageTest, DetectsGreyLabelsAndColour) {
  cv::Mat grey16(3, 3, CV_16UC1, cv::Scalar(0));
  grey16.at<uint16_t>(1, 1) = 40000;
  absl::StatusOr<cv::Mat> labels = LabelsFromImage(grey16);
  ASSERT_TRUE(labels.ok()) << labels.status();
  EXPECT_EQ(labels->type(), CV_32SC1);
  EXPECT_EQ(labels->at<int32_t>(1, 1), 40000);
  cv::Mat rgba(2, 2, CV_8UC4, cv::Scalar(5, 5, 5, 255));
  rgba.at<cv::Vec4b>(0, 0) = cv::Vec4b(9, 9, 9, 0);  // transparent = none
  labels = LabelsFromImage(rgba);
  ASSERT_TRUE(labels.ok()) << labels.status();
  EXPECT_EQ(labels->at<int32_t>(0, 0), 0);
  EXPECT_EQ(labels->at<int32_t>(1, 1), 1);
  EXPECT_EQ(LabelsFromImage(cv::Mat(2, 2, CV_32FC1)).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// ---------------------------------------------------------------------------
// Real data.

std::filesystem::path RoomsDataRoot() {
  const char* env = std::getenv("SEEKMAP_DATA");
  const std::string root = env != nullptr && *env != '\0' ? env : SEEKMAP_DATA_DEFAULT;
  return std::filesystem::path(root) / "rooms";
}

#define SKIP_IF_MISSING(path)                                                                     \
  do {                                                                                            \
    if (!std::filesystem::exists(path)) {                                                         \
      std::fprintf(stderr, "\n*** SKIPPED: real data not found at %s (set SEEKMAP_DATA) ***\n\n", \
                   (path).c_str());                                                               \
      GTEST_SKIP() << "SKIPPED: real data not found at " << (path);                               \
    }                                                                                             \
  } while (0)

struct CheckCase {
  const char* map;       // under rooms/rose2_dev/full/
  const char* baseline;  // baseline_ipa_<baseline>.png
  // datasets.md section 3, %.
  double precision_mean, precision_pooled, recall_mean, recall_pooled;
};

class Rose2CheckValuesTest : public testing::TestWithParam<CheckCase> {};

TEST_P(Rose2CheckValuesTest, ReproducesDatasetsMdCheckValues) {
  const CheckCase& c = GetParam();
  const std::filesystem::path dir = RoomsDataRoot() / "rose2_dev" / "full" / c.map;
  const std::filesystem::path gt_path = dir / "gt_colored.png";
  const std::filesystem::path seg_path = dir / (std::string("baseline_ipa_") + c.baseline + ".png");
  SKIP_IF_MISSING(gt_path.string());
  SKIP_IF_MISSING(seg_path.string());
  const cv::Mat gt_color = cv::imread(gt_path.string(), cv::IMREAD_COLOR);
  const cv::Mat seg_image = cv::imread(seg_path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(gt_color.empty()) << gt_path;
  ASSERT_FALSE(seg_image.empty()) << seg_path;
  // ROSE2 evaluation.py: GT colours of <= 200 px dropped, segments not.
  const absl::StatusOr<cv::Mat> rooms = LabelsFromColorImage(gt_color, 200);
  ASSERT_TRUE(rooms.ok()) << rooms.status();
  const absl::StatusOr<cv::Mat> segments = LabelsFromImage(seg_image);
  ASSERT_TRUE(segments.ok()) << segments.status();
  SegmentationMetricOptions options;
  options.max_dropped_segment_area_px = 0;
  const absl::StatusOr<SegmentationScores> s = ScoreSegmentation(*segments, *rooms, options);
  ASSERT_TRUE(s.ok()) << s.status();
  constexpr double kTolerancePercent = 0.001;
  EXPECT_NEAR(100.0 * s->precision_mean, c.precision_mean, kTolerancePercent);
  EXPECT_NEAR(100.0 * s->precision_pooled, c.precision_pooled, kTolerancePercent);
  EXPECT_NEAR(100.0 * s->recall_mean, c.recall_mean, kTolerancePercent);
  EXPECT_NEAR(100.0 * s->recall_pooled, c.recall_pooled, kTolerancePercent);
  std::printf("%s %s: %.3f / %.3f / %.3f / %.3f (%zu segments, %zu rooms)\n", c.map, c.baseline,
              100.0 * s->precision_mean, 100.0 * s->precision_pooled, 100.0 * s->recall_mean,
              100.0 * s->recall_pooled, s->segments.size(), s->rooms.size());
}

INSTANTIATE_TEST_SUITE_P(
    DatasetsMd, Rose2CheckValuesTest,
    testing::Values(CheckCase{"freiburg_building79", "voronoi", 96.144, 98.933, 64.786, 59.050},
                    CheckCase{"freiburg_building79", "morphological", 93.701, 93.451, 88.912,
                              87.747},
                    CheckCase{"map15", "distance", 90.360, 91.519, 81.902, 83.575}),
    [](const testing::TestParamInfo<CheckCase>& info) {
      return std::string(info.param.map) + "_" + info.param.baseline;
    });

// The 20 IPA maps and their GT room counts under the Bormann rule
// (ipa/manifest.csv; 557 in all).
constexpr std::pair<const char*, int> kIpaMaps[] = {
    {"lab_ipa", 10},          {"lab_c_scan", 17}, {"Freiburg52_scan", 10},
    {"Freiburg79_scan", 20},  {"lab_b_scan", 24}, {"lab_intel", 26},
    {"Freiburg101_scan", 11}, {"lab_d_scan", 15}, {"lab_f_scan", 63},
    {"lab_a_scan", 46},       {"NLB", 56},        {"office_a", 27},
    {"office_b", 30},         {"office_c", 34},   {"office_d", 25},
    {"office_e", 32},         {"office_f", 27},   {"office_g", 36},
    {"office_h", 21},         {"office_i", 27}};

std::filesystem::path IpaMap(const std::string& name) {
  return RoomsDataRoot() / "ipa" / "maps" / (name + ".png");
}

TEST(IpaRealDataTest, GroundTruthRoomCountsMatchManifest) {
  const std::filesystem::path first = IpaMap("lab_ipa_gt_segmentation");
  SKIP_IF_MISSING(first.string());
  int total = 0;
  for (const auto& [name, expected] : kIpaMaps) {
    const std::filesystem::path path = IpaMap(std::string(name) + "_gt_segmentation");
    const cv::Mat grey = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty()) << path;
    const absl::StatusOr<cv::Mat> rooms = RoomsFromIpaGroundTruth(grey);
    ASSERT_TRUE(rooms.ok()) << path << ": " << rooms.status();
    double max_label = 0.0;
    cv::minMaxLoc(*rooms, nullptr, &max_label);
    EXPECT_EQ(static_cast<int>(max_label), expected) << name;
    total += static_cast<int>(max_label);
  }
  EXPECT_EQ(total, 557);
}

TEST(IpaRealDataTest, GroundTruthAsLabelsIsPerfectAndWholeMapIsOneRoomIsNot) {
  const std::filesystem::path gt_path = IpaMap("lab_ipa_gt_segmentation");
  const std::filesystem::path map_path = IpaMap("lab_ipa");
  SKIP_IF_MISSING(gt_path.string());
  SKIP_IF_MISSING(map_path.string());
  const absl::StatusOr<cv::Mat> rooms =
      RoomsFromIpaGroundTruth(cv::imread(gt_path.string(), cv::IMREAD_GRAYSCALE));
  ASSERT_TRUE(rooms.ok()) << rooms.status();

  // The GT itself, through a 16-bit label PNG as the tool would read it.
  cv::Mat labels16;
  rooms->convertTo(labels16, CV_16U);
  std::vector<uchar> png;
  ASSERT_TRUE(cv::imencode(".png", labels16, png));
  const absl::StatusOr<cv::Mat> decoded = LabelsFromImage(cv::imdecode(png, cv::IMREAD_UNCHANGED));
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  absl::StatusOr<SegmentationScores> s = ScoreSegmentation(*decoded, *rooms);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_DOUBLE_EQ(s->precision_mean, 1.0);
  EXPECT_DOUBLE_EQ(s->precision_pooled, 1.0);
  EXPECT_DOUBLE_EQ(s->recall_mean, 1.0);
  EXPECT_DOUBLE_EQ(s->recall_pooled, 1.0);
  EXPECT_EQ(s->segments.size(), 10u);

  // Every free pixel of the map (grey >= 250) one segment: it contains
  // every room, so recall is 100 %; precision is the largest room's share of
  // the free space (doorways and dropped mini rooms count against it).
  // Regression value of this implementation, not a published number.
  const cv::Mat map = cv::imread(map_path.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(map.empty()) << map_path;
  cv::Mat one_room = Labels(map.rows, map.cols);
  one_room.setTo(cv::Scalar(1), map >= 250);
  s = ScoreSegmentation(one_room, *rooms);
  ASSERT_TRUE(s.ok()) << s.status();
  std::printf("lab_ipa whole map = one room: precision %.3f / %.3f, recall %.3f / %.3f %%\n",
              100.0 * s->precision_mean, 100.0 * s->precision_pooled, 100.0 * s->recall_mean,
              100.0 * s->recall_pooled);
  EXPECT_EQ(s->segments.size(), 1u);
  EXPECT_DOUBLE_EQ(s->precision_mean, s->precision_pooled);  // one segment
  EXPECT_NEAR(100.0 * s->precision_mean, 24.651, 0.001);
  EXPECT_DOUBLE_EQ(s->recall_mean, 1.0);
  EXPECT_DOUBLE_EQ(s->recall_pooled, 1.0);
}

}  // namespace
}  // namespace seekmap::rooms
