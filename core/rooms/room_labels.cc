#include "core/rooms/room_labels.h"

#include <cstdint>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_format.h"
#include "opencv2/imgproc.hpp"

namespace seekmap::rooms {
namespace {

absl::Status CheckNotEmpty(const cv::Mat& image, const char* what) {
  if (image.empty() || image.dims != 2) {
    return absl::InvalidArgumentError(absl::StrFormat("%s: empty or not a 2-D image", what));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status IpaGroundTruthOptions::Validate() const {
  if (free_min_grey < 0 || free_min_grey > 255) {
    return absl::InvalidArgumentError(
        absl::StrFormat("free_min_grey: must be in [0, 255], got %d", free_min_grey));
  }
  if (max_dropped_room_area_px < 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "max_dropped_room_area_px: must be >= 0, got %d", max_dropped_room_area_px));
  }
  return absl::OkStatus();
}

absl::StatusOr<cv::Mat> RoomsFromIpaGroundTruth(const cv::Mat& gt_grey,
                                                const IpaGroundTruthOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (absl::Status s = CheckNotEmpty(gt_grey, "IPA ground truth"); !s.ok()) return s;
  if (gt_grey.type() != CV_8UC1) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "IPA ground truth: expected 8-bit grey (CV_8UC1), got type %d with %d channel(s)",
        gt_grey.type(), gt_grey.channels()));
  }
  cv::Mat free = gt_grey >= options.free_min_grey;  // 255 / 0
  cv::Mat components;
  const int n = cv::connectedComponents(free, components, 8, CV_32S);
  // connectedComponents numbers components in raster order of their first
  // pixel (background 0), the same order as IPA's row-major flood fill.
  std::vector<int64_t> area(n, 0);
  for (int y = 0; y < components.rows; ++y) {
    const int32_t* row = components.ptr<int32_t>(y);
    for (int x = 0; x < components.cols; ++x) ++area[row[x]];
  }
  std::vector<int32_t> relabel(n, 0);
  int32_t next = 1;
  for (int i = 1; i < n; ++i) {
    if (area[i] > options.max_dropped_room_area_px) relabel[i] = next++;
  }
  for (int y = 0; y < components.rows; ++y) {
    int32_t* row = components.ptr<int32_t>(y);
    for (int x = 0; x < components.cols; ++x) row[x] = relabel[row[x]];
  }
  return components;
}

absl::StatusOr<cv::Mat> LabelsFromColorImage(const cv::Mat& color,
                                             int64_t max_dropped_color_area_px) {
  if (absl::Status s = CheckNotEmpty(color, "colour labels"); !s.ok()) return s;
  if (color.type() != CV_8UC3 && color.type() != CV_8UC4) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "colour labels: expected 8-bit colour with 3 or 4 channels, got type %d with %d "
        "channel(s)",
        color.type(), color.channels()));
  }
  if (max_dropped_color_area_px < 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "max_dropped_color_area_px: must be >= 0, got %d", max_dropped_color_area_px));
  }
  const int channels = color.channels();
  // First pass: colour key (24-bit) -> first-seen index, pixel counts.
  absl::flat_hash_map<uint32_t, int32_t> index;
  std::vector<int64_t> area;
  cv::Mat labels(color.size(), CV_32SC1);
  for (int y = 0; y < color.rows; ++y) {
    const uint8_t* in = color.ptr<uint8_t>(y);
    int32_t* out = labels.ptr<int32_t>(y);
    for (int x = 0; x < color.cols; ++x, in += channels) {
      const uint32_t key = static_cast<uint32_t>(in[0]) | (static_cast<uint32_t>(in[1]) << 8) |
                           (static_cast<uint32_t>(in[2]) << 16);
      if (key == 0 || (channels == 4 && in[3] == 0)) {
        out[x] = 0;
        continue;
      }
      auto [it, inserted] = index.try_emplace(key, static_cast<int32_t>(area.size()) + 1);
      if (inserted) area.push_back(0);
      ++area[it->second - 1];
      out[x] = it->second;
    }
  }
  // Second pass: drop small colours, renumber densely keeping the order.
  std::vector<int32_t> relabel(area.size() + 1, 0);
  int32_t next = 1;
  for (size_t i = 0; i < area.size(); ++i) {
    if (area[i] > max_dropped_color_area_px) relabel[i + 1] = next++;
  }
  for (int y = 0; y < labels.rows; ++y) {
    int32_t* row = labels.ptr<int32_t>(y);
    for (int x = 0; x < labels.cols; ++x) row[x] = relabel[row[x]];
  }
  return labels;
}

absl::StatusOr<cv::Mat> LabelsFromGreyImage(const cv::Mat& grey) {
  if (absl::Status s = CheckNotEmpty(grey, "grey labels"); !s.ok()) return s;
  if (grey.type() != CV_16UC1 && grey.type() != CV_8UC1) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "grey labels: expected one channel of 8 or 16 bit, got type %d with %d channel(s)",
        grey.type(), grey.channels()));
  }
  cv::Mat labels;
  grey.convertTo(labels, CV_32S);  // exact for unsigned 8/16-bit values
  return labels;
}

absl::StatusOr<cv::Mat> LabelsFromImage(const cv::Mat& image) {
  if (absl::Status s = CheckNotEmpty(image, "labels"); !s.ok()) return s;
  if (image.channels() == 1 && (image.depth() == CV_8U || image.depth() == CV_16U)) {
    return LabelsFromGreyImage(image);
  }
  if ((image.channels() == 3 || image.channels() == 4) && image.depth() == CV_8U) {
    return LabelsFromColorImage(image, 0);
  }
  return absl::InvalidArgumentError(absl::StrFormat(
      "labels: unsupported image (%d channel(s), depth %d): expected a 16- or 8-bit grey label "
      "image or an 8-bit colour segmentation",
      image.channels(), image.depth()));
}

}  // namespace seekmap::rooms
