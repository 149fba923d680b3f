// Room-segmentation precision/recall of a found labelling against ground
// truth, after the evaluation of
//   R. Bormann, F. Jordan, W. Li, J. Hampp, M. Haegele, "Room Segmentation:
//   Survey, Implementation, and Analysis", ICRA 2016
// (ipa_room_segmentation/common/src/evaluation_segmentation.cpp,
// EvaluationSegmentation::computePrecisionRecall), which ROSE2
// (declutter-reconstruct code/util/evaluation.py) re-implements.
//
// Definitions (all areas in pixels, every pixel of a label counts):
//   overlap(s, r) = number of pixels with segment label s and room label r.
//   Segments (labels != 0 of `segment_labels`) and rooms (labels != 0 of
//   `room_labels`) with area <= the options' thresholds are dropped first;
//   their pixels then count as "no segment" / "no room".
//   precision_mean   = mean over kept segments s of max_r overlap(s,r) / |s|
//   precision_pooled = sum_s max_r overlap(s,r) / sum_s |s|
//   recall_mean      = mean over kept rooms r of max_s overlap(s,r) / |r|
//   recall_pooled    = sum_r max_s overlap(s,r) / sum_r |r|
// The area |s| of a segment is ALL its pixels, also those outside every room
// (walls, unknown space, dropped rooms): a segment that leaks into
// non-room space loses precision. This is what both reference
// implementations do (IPA: seg_points_vector[v].size(); ROSE2:
// len(seg_dictionary[color])). Likewise |r| is all pixels of the room. A
// segment that overlaps no room scores 0 but still counts (the max starts at
// 0 in both references).
// Bormann 2016 and ROSE2 call the mean "micro" and the pooled one "macro".
//
// Pure: no I/O, no threads; thread-compatible (no shared state).
#ifndef SEEKMAP_CORE_ROOMS_SEGMENTATION_METRIC_H_
#define SEEKMAP_CORE_ROOMS_SEGMENTATION_METRIC_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "opencv2/core/mat.hpp"

namespace seekmap::rooms {

struct SegmentationMetricOptions {
  // Found segments with at most this many pixels are dropped before the
  // overlap is computed. Default 100 (IPA evaluation_segmentation.cpp keeps
  // `size() > 100`). ROSE2's evaluation.py drops no segment: use 0 to
  // reproduce its numbers. >= 0.
  int64_t max_dropped_segment_area_px = 100;
  // GT rooms with at most this many pixels are dropped. Default 100 (IPA).
  // >= 0.
  int64_t max_dropped_room_area_px = 100;

  // OK, or InvalidArgument naming the offending field.
  absl::Status Validate() const;
};

// How one kept segment (or room) matched its best partner.
struct LabelMatch {
  int32_t label = 0;       // the label value in the input image
  int64_t area_px = 0;     // all pixels with that label
  int32_t best_label = 0;  // label of the partner with the largest overlap;
                           // 0 if it overlaps nothing kept
  int64_t overlap_px = 0;  // that largest overlap
};

struct SegmentationScores {
  // Fractions in [0, 1] (multiply by 100 for %). precision_* are NaN when no
  // segment is kept (the references divide 0 by 0 there too).
  double precision_mean = 0.0;
  double precision_pooled = 0.0;
  double recall_mean = 0.0;
  double recall_pooled = 0.0;
  // Kept segments and rooms, ordered by label value.
  std::vector<LabelMatch> segments;
  std::vector<LabelMatch> rooms;
  int64_t dropped_segments = 0;  // distinct labels removed by the area rule
  int64_t dropped_rooms = 0;
};

// Scores `segment_labels` against `room_labels`. Both must be CV_32SC1 of the
// same, non-zero size; label 0 = none, any other value (also negative) is one
// segment/room (labels need not be contiguous or connected). Errors:
// InvalidArgument for a wrong type or size, or invalid options;
// FailedPrecondition when the ground truth keeps no room (nothing to score).
absl::StatusOr<SegmentationScores> ScoreSegmentation(
    const cv::Mat& segment_labels, const cv::Mat& room_labels,
    const SegmentationMetricOptions& options = SegmentationMetricOptions());

}  // namespace seekmap::rooms

#endif  // SEEKMAP_CORE_ROOMS_SEGMENTATION_METRIC_H_
