#include "tools/eval/rooms_score_command.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_format.h"
#include "core/rooms/room_labels.h"
#include "core/rooms/segmentation_metric.h"
#include "opencv2/core.hpp"
#include "opencv2/imgcodecs.hpp"

namespace seekmap::eval {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

// ROSE2's evaluation.py: GT colours with <= threshold_color (200) pixels are
// anti-aliasing, not rooms; found segments are not filtered at all.
constexpr int64_t kRose2MaxDroppedGtColorPx = 200;
constexpr int64_t kRose2MaxDroppedSegmentPx = 0;

enum class GtFormat { kIpa, kRose2 };

int UsageError(const std::string& message) {
  std::fprintf(stderr, "seekmap-eval rooms-score: %s\n\n%s", message.c_str(),
               RoomsScoreUsage().c_str());
  return kExitUsage;
}

bool ParseNonNegative(const std::string& text, int64_t* out) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), *out);
  return ec == std::errc() && ptr == text.data() + text.size() && *out >= 0;
}

// Decodes `path` with `flags`; the error names the file and why.
absl::StatusOr<cv::Mat> ReadImage(const std::string& path, int flags, const char* what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return absl::NotFoundError(absl::StrFormat("%s %s: no such file", what, path));
  }
  cv::Mat image;
  try {
    image = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    return absl::DataLossError(absl::StrFormat("%s %s: cannot decode: %s", what, path, e.what()));
  }
  if (image.empty()) {
    return absl::DataLossError(
        absl::StrFormat("%s %s: cannot decode (not an image OpenCV can read)", what, path));
  }
  return image;
}

std::string DescribeLabelImage(const cv::Mat& image) {
  if (image.channels() == 1) {
    return absl::StrFormat("%d-bit grey label image", image.depth() == CV_16U ? 16 : 8);
  }
  return absl::StrFormat("%d-channel colour segmentation (one segment per colour)",
                         image.channels());
}

std::string Percent(double fraction) {
  if (std::isnan(fraction)) return "n/a (no segment)";
  return absl::StrFormat("%.3f %%", 100.0 * fraction);
}

}  // namespace

std::string RoomsScoreUsage() {
  return "usage: seekmap-eval rooms-score --gt GT.png --labels LABELS.png --format ipa|rose2\n"
         "                                [--max-dropped-segment-px N] [--max-dropped-room-px N]\n"
         "                                [--free-min-grey G] [--per-label]\n"
         "\n"
         "Precision and recall of a room segmentation against ground truth (Bormann et al.,\n"
         "ICRA 2016, IPA evaluation_segmentation.cpp): overlap matrix of found segments and GT\n"
         "rooms; precision = mean over segments of (largest overlap with one room / segment\n"
         "area), recall = mean over rooms of (largest overlap with one segment / room area);\n"
         "'pooled' = sum of largest overlaps / total area. A segment's area is all its pixels.\n"
         "\n"
         "  --gt GT.png        ground truth, in the convention of --format:\n"
         "                     ipa:   <map>_gt_segmentation.png, read as 8-bit grey; rooms are\n"
         "                            8-connected components of grey >= --free-min-grey\n"
         "                     rose2: gt_colored.png, one flat colour per room, black = none;\n"
         "                            colours of <= 200 px (anti-aliasing) are not rooms\n"
         "  --labels LABELS    the found segmentation, type auto-detected from the file:\n"
         "                     1 channel (16- or 8-bit PNG): pixel value = segment id, 0 = none;\n"
         "                     3/4 channels (8-bit): each distinct non-black colour = one\n"
         "                     segment (alpha 0 = none), as the IPA/ROSE2 baseline images\n"
         "  --format ipa|rose2 ground-truth convention (required)\n"
         "  --max-dropped-segment-px N\n"
         "                     drop found segments of <= N px (default: ipa 100 as IPA's\n"
         "                     evaluation; rose2 0, ROSE2's evaluation.py filters none)\n"
         "  --max-dropped-room-px N\n"
         "                     drop GT rooms of <= N px (default 100; with rose2 the colours\n"
         "                     of <= 200 px are removed before)\n"
         "  --free-min-grey G  ipa only: free threshold (default 250 as datasets.md; IPA's\n"
         "                     cv::threshold(250) is > 250, i.e. 251)\n"
         "  --per-label        also list every kept segment and room with its best match\n"
         "\n"
         "Exit status: 0 computed; 1 missing/undecodable/mismatched image or no GT room;\n"
         "2 usage.\n";
}

int RunRoomsScore(int argc, char** argv) {
  std::string gt_path, labels_path, format_text;
  std::optional<int64_t> max_dropped_segment_px, max_dropped_room_px;
  int64_t free_min_grey = 250;
  bool free_min_grey_given = false;
  bool per_label = false;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) return false;
      *out = argv[++i];
      return true;
    };
    std::string text;
    if (arg == "--help" || arg == "-h") {
      std::fputs(RoomsScoreUsage().c_str(), stdout);
      return kExitOk;
    } else if (arg == "--gt") {
      if (!value(&gt_path)) return UsageError("--gt needs a file");
    } else if (arg == "--labels") {
      if (!value(&labels_path)) return UsageError("--labels needs a file");
    } else if (arg == "--format") {
      if (!value(&format_text)) return UsageError("--format needs ipa or rose2");
    } else if (arg == "--max-dropped-segment-px" || arg == "--max-dropped-room-px") {
      int64_t n = 0;
      if (!value(&text) || !ParseNonNegative(text, &n)) {
        return UsageError(std::string(arg) + " needs an integer >= 0");
      }
      (arg == "--max-dropped-segment-px" ? max_dropped_segment_px : max_dropped_room_px) = n;
    } else if (arg == "--free-min-grey") {
      if (!value(&text) || !ParseNonNegative(text, &free_min_grey) || free_min_grey > 255) {
        return UsageError("--free-min-grey needs an integer in [0, 255]");
      }
      free_min_grey_given = true;
    } else if (arg == "--per-label") {
      per_label = true;
    } else {
      return UsageError("unknown argument '" + std::string(arg) + "'");
    }
  }
  if (gt_path.empty()) return UsageError("--gt is required");
  if (labels_path.empty()) return UsageError("--labels is required");
  if (format_text.empty()) return UsageError("--format is required (ipa or rose2)");
  GtFormat format;
  if (format_text == "ipa") {
    format = GtFormat::kIpa;
  } else if (format_text == "rose2") {
    format = GtFormat::kRose2;
  } else {
    return UsageError("--format: '" + format_text + "' is neither ipa nor rose2");
  }
  if (free_min_grey_given && format != GtFormat::kIpa) {
    return UsageError("--free-min-grey applies to --format ipa only");
  }

  auto fail = [](const absl::Status& status) {
    std::fprintf(stderr, "seekmap-eval rooms-score: %s\n", std::string(status.message()).c_str());
    return kExitFailure;
  };

  // Ground truth.
  absl::StatusOr<cv::Mat> gt_rooms;
  if (format == GtFormat::kIpa) {
    // cv::IMREAD_GRAYSCALE is what IPA's cv::imread(file, CV_8U) does.
    absl::StatusOr<cv::Mat> grey = ReadImage(gt_path, cv::IMREAD_GRAYSCALE, "ground truth");
    if (!grey.ok()) return fail(grey.status());
    rooms::IpaGroundTruthOptions gt_options;
    gt_options.free_min_grey = static_cast<int>(free_min_grey);
    // The metric drops the small rooms; keep them all here so that the
    // report counts them as dropped.
    gt_options.max_dropped_room_area_px = 0;
    gt_rooms = rooms::RoomsFromIpaGroundTruth(*grey, gt_options);
  } else {
    absl::StatusOr<cv::Mat> color = ReadImage(gt_path, cv::IMREAD_COLOR, "ground truth");
    if (!color.ok()) return fail(color.status());
    gt_rooms = rooms::LabelsFromColorImage(*color, kRose2MaxDroppedGtColorPx);
  }
  if (!gt_rooms.ok()) {
    return fail(absl::Status(
        gt_rooms.status().code(),
        absl::StrFormat("ground truth %s: %s", gt_path, std::string(gt_rooms.status().message()))));
  }

  // Found segmentation: IMREAD_UNCHANGED keeps 16-bit depth and alpha.
  absl::StatusOr<cv::Mat> label_image = ReadImage(labels_path, cv::IMREAD_UNCHANGED, "labels");
  if (!label_image.ok()) return fail(label_image.status());
  absl::StatusOr<cv::Mat> segments = rooms::LabelsFromImage(*label_image);
  if (!segments.ok()) {
    return fail(absl::Status(
        segments.status().code(),
        absl::StrFormat("labels %s: %s", labels_path, std::string(segments.status().message()))));
  }
  if (segments->size() != gt_rooms->size()) {
    return fail(absl::InvalidArgumentError(
        absl::StrFormat("labels %s is %dx%d px but ground truth %s is %dx%d px", labels_path,
                        segments->cols, segments->rows, gt_path, gt_rooms->cols, gt_rooms->rows)));
  }

  rooms::SegmentationMetricOptions options;
  options.max_dropped_segment_area_px = max_dropped_segment_px.value_or(
      format == GtFormat::kIpa ? options.max_dropped_segment_area_px : kRose2MaxDroppedSegmentPx);
  options.max_dropped_room_area_px = max_dropped_room_px.value_or(options.max_dropped_room_area_px);
  absl::StatusOr<rooms::SegmentationScores> scores =
      rooms::ScoreSegmentation(*segments, *gt_rooms, options);
  if (!scores.ok()) {
    return fail(absl::Status(scores.status().code(),
                             absl::StrFormat("%s vs %s: %s", labels_path, gt_path,
                                             std::string(scores.status().message()))));
  }

  std::printf("ground truth:     %s (%s)\n", gt_path.c_str(), format_text.c_str());
  std::printf("labels:           %s (%s)\n", labels_path.c_str(),
              DescribeLabelImage(*label_image).c_str());
  std::printf("segments:         %zu (dropped %lld of <= %lld px)\n", scores->segments.size(),
              static_cast<long long>(scores->dropped_segments),
              static_cast<long long>(options.max_dropped_segment_area_px));
  std::printf("gt rooms:         %zu (dropped %lld of <= %lld px%s)\n", scores->rooms.size(),
              static_cast<long long>(scores->dropped_rooms),
              static_cast<long long>(options.max_dropped_room_area_px),
              format == GtFormat::kRose2 ? "; colours of <= 200 px removed before" : "");
  std::printf("precision mean:   %s\n", Percent(scores->precision_mean).c_str());
  std::printf("precision pooled: %s\n", Percent(scores->precision_pooled).c_str());
  std::printf("recall mean:      %s\n", Percent(scores->recall_mean).c_str());
  std::printf("recall pooled:    %s\n", Percent(scores->recall_pooled).c_str());
  if (per_label) {
    auto list = [](const char* title, const std::vector<rooms::LabelMatch>& matches) {
      std::printf("%s (label, area px, best match, overlap px, overlap/area %%):\n", title);
      for (const rooms::LabelMatch& m : matches) {
        std::printf("  %8d %9lld %8d %9lld %8.3f\n", m.label, static_cast<long long>(m.area_px),
                    m.best_label, static_cast<long long>(m.overlap_px),
                    100.0 * static_cast<double>(m.overlap_px) / static_cast<double>(m.area_px));
      }
    };
    list("segments", scores->segments);
    list("gt rooms", scores->rooms);
  }
  return kExitOk;
}

}  // namespace seekmap::eval
