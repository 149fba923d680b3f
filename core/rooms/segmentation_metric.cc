#include "core/rooms/segmentation_metric.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_format.h"

namespace seekmap::rooms {
namespace {

// Pixel count per non-zero label of a CV_32SC1 image.
absl::flat_hash_map<int32_t, int64_t> CountLabels(const cv::Mat& labels) {
  absl::flat_hash_map<int32_t, int64_t> counts;
  for (int y = 0; y < labels.rows; ++y) {
    const int32_t* row = labels.ptr<int32_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (row[x] != 0) ++counts[row[x]];
    }
  }
  return counts;
}

// The labels with area > max_dropped_area_px, sorted, mapped to dense
// indices; `*dropped` gets the number of the others.
absl::flat_hash_map<int32_t, int> KeptIndex(const absl::flat_hash_map<int32_t, int64_t>& counts,
                                            int64_t max_dropped_area_px,
                                            std::vector<LabelMatch>* kept, int64_t* dropped) {
  kept->clear();
  *dropped = 0;
  for (const auto& [label, area] : counts) {
    if (area > max_dropped_area_px) {
      kept->push_back(LabelMatch{.label = label, .area_px = area});
    } else {
      ++*dropped;
    }
  }
  std::sort(kept->begin(), kept->end(),
            [](const LabelMatch& a, const LabelMatch& b) { return a.label < b.label; });
  absl::flat_hash_map<int32_t, int> index;
  for (size_t i = 0; i < kept->size(); ++i) index[(*kept)[i].label] = static_cast<int>(i);
  return index;
}

absl::Status CheckLabelImage(const cv::Mat& image, const char* what) {
  if (image.empty()) return absl::InvalidArgumentError(absl::StrFormat("%s: empty image", what));
  if (image.type() != CV_32SC1) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: expected a CV_32SC1 label image, got type %d with %d channel(s)", what,
                        image.type(), image.channels()));
  }
  if (image.dims != 2) {
    return absl::InvalidArgumentError(absl::StrFormat("%s: expected a 2-D image", what));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status SegmentationMetricOptions::Validate() const {
  if (max_dropped_segment_area_px < 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "max_dropped_segment_area_px: must be >= 0, got %d", max_dropped_segment_area_px));
  }
  if (max_dropped_room_area_px < 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "max_dropped_room_area_px: must be >= 0, got %d", max_dropped_room_area_px));
  }
  return absl::OkStatus();
}

absl::StatusOr<SegmentationScores> ScoreSegmentation(const cv::Mat& segment_labels,
                                                     const cv::Mat& room_labels,
                                                     const SegmentationMetricOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (absl::Status s = CheckLabelImage(segment_labels, "segment labels"); !s.ok()) return s;
  if (absl::Status s = CheckLabelImage(room_labels, "room labels"); !s.ok()) return s;
  if (segment_labels.size() != room_labels.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "size mismatch: segment labels are %dx%d (width x height), room labels %dx%d",
        segment_labels.cols, segment_labels.rows, room_labels.cols, room_labels.rows));
  }

  SegmentationScores scores;
  const absl::flat_hash_map<int32_t, int> seg_index =
      KeptIndex(CountLabels(segment_labels), options.max_dropped_segment_area_px, &scores.segments,
                &scores.dropped_segments);
  const absl::flat_hash_map<int32_t, int> room_index =
      KeptIndex(CountLabels(room_labels), options.max_dropped_room_area_px, &scores.rooms,
                &scores.dropped_rooms);
  if (scores.rooms.empty()) {
    return absl::FailedPreconditionError(
        absl::StrFormat("room labels: no ground-truth room larger than %d px (of %d labelled)",
                        options.max_dropped_room_area_px, scores.dropped_rooms));
  }

  // Sparse overlap matrix: key = segment index * #rooms + room index.
  const int64_t num_rooms = static_cast<int64_t>(scores.rooms.size());
  absl::flat_hash_map<int64_t, int64_t> overlap;
  for (int y = 0; y < segment_labels.rows; ++y) {
    const int32_t* seg_row = segment_labels.ptr<int32_t>(y);
    const int32_t* room_row = room_labels.ptr<int32_t>(y);
    int32_t last_seg = 0, last_room = 0;
    int64_t* last_cell = nullptr;
    for (int x = 0; x < segment_labels.cols; ++x) {
      if (seg_row[x] == 0 || room_row[x] == 0) continue;
      // Runs of equal label pairs are the common case: skip the hash lookup.
      if (last_cell != nullptr && seg_row[x] == last_seg && room_row[x] == last_room) {
        ++*last_cell;
        continue;
      }
      const auto s = seg_index.find(seg_row[x]);
      const auto r = room_index.find(room_row[x]);
      if (s == seg_index.end() || r == room_index.end()) {
        last_cell = nullptr;
        continue;
      }
      last_seg = seg_row[x];
      last_room = room_row[x];
      // Valid until the next insertion (which may rehash); every insertion
      // goes through this line and replaces the pointer.
      last_cell = &overlap[s->second * num_rooms + r->second];
      ++*last_cell;
    }
  }
  for (const auto& [key, count] : overlap) {
    LabelMatch& seg = scores.segments[key / num_rooms];
    LabelMatch& room = scores.rooms[key % num_rooms];
    // Only the largest overlap enters the scores. On a tie the partner with
    // the smaller label is reported (the references keep the first in their
    // own order; the scores are the same).
    if (count > seg.overlap_px || (count == seg.overlap_px && room.label < seg.best_label)) {
      seg.overlap_px = count;
      seg.best_label = room.label;
    }
    if (count > room.overlap_px || (count == room.overlap_px && seg.label < room.best_label)) {
      room.overlap_px = count;
      room.best_label = seg.label;
    }
  }

  auto summarize = [](const std::vector<LabelMatch>& matches, double* mean, double* pooled) {
    if (matches.empty()) {
      *mean = *pooled = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    double sum_ratio = 0.0;
    int64_t sum_overlap = 0, sum_area = 0;
    for (const LabelMatch& m : matches) {
      sum_ratio += static_cast<double>(m.overlap_px) / static_cast<double>(m.area_px);
      sum_overlap += m.overlap_px;
      sum_area += m.area_px;
    }
    *mean = sum_ratio / static_cast<double>(matches.size());
    *pooled = static_cast<double>(sum_overlap) / static_cast<double>(sum_area);
  };
  summarize(scores.segments, &scores.precision_mean, &scores.precision_pooled);
  summarize(scores.rooms, &scores.recall_mean, &scores.recall_pooled);
  return scores;
}

}  // namespace seekmap::rooms
