// Conversions of decoded images into CV_32SC1 label images (0 = none) for
// ScoreSegmentation (core/rooms/segmentation_metric.h): ground truth in the
// IPA and ROSE2 conventions (docs: ../shared/docs/datasets.md section 3) and
// found segmentations as label or colour images. Decoding the files is the
// caller's job (the tool uses cv::imread); these functions are pure.
#ifndef SEEKMAP_CORE_ROOMS_ROOM_LABELS_H_
#define SEEKMAP_CORE_ROOMS_ROOM_LABELS_H_

#include <cstdint>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "opencv2/core/mat.hpp"

namespace seekmap::rooms {

struct IpaGroundTruthOptions {
  // A GT pixel is free (may belong to a room) iff grey >= free_min_grey.
  // Default 250 as datasets.md and the dataset's SOURCE.txt state. NOTE: the
  // IPA code runs cv::threshold(gt, bw, 250, 255, THRESH_BINARY), i.e.
  // grey > 250, which is free_min_grey = 251; the two differ on the few
  // anti-aliased pixels of value 250 (see segmentation_metric_test.cc).
  int free_min_grey = 250;
  // Connected components (8-connectivity) with at most this many pixels are
  // dropped. Default 100 (Bormann 2016: 557 rooms over the 20 maps). >= 0.
  int64_t max_dropped_room_area_px = 100;

  absl::Status Validate() const;
};

// IPA format: `gt_grey` is `<name>_gt_segmentation.png` decoded as 8-bit
// grey (CV_8UC1; cv::IMREAD_GRAYSCALE, as IPA's cv::imread(.., CV_8U)): the
// map with black lines across doorways. Rooms = 8-connected components of
// free pixels, numbered 1..n in raster order of their first pixel (the order
// of IPA's flood fill); dropped components and occupied pixels are 0.
absl::StatusOr<cv::Mat> RoomsFromIpaGroundTruth(
    const cv::Mat& gt_grey, const IpaGroundTruthOptions& options = IpaGroundTruthOptions());

// Colour labelling (ROSE2 gt_colored.png, the IPA/ROSE2 baseline images, any
// "random colour per segment" picture): every distinct non-black colour is
// one label, whether connected or not. `color` is CV_8UC3 (BGR as from
// cv::imread; channel order does not matter) or CV_8UC4, where pixels with
// alpha 0 are none too and alpha is otherwise ignored. Colours with at most
// `max_dropped_color_area_px` pixels become 0 (ROSE2 GT: 200, the
// anti-aliased edge colours; segmentations: 0). Labels are 1..n in raster
// order of each colour's first pixel.
absl::StatusOr<cv::Mat> LabelsFromColorImage(const cv::Mat& color,
                                             int64_t max_dropped_color_area_px);

// Grey label image: CV_16UC1 (16-bit PNG) or CV_8UC1; each pixel value is a
// label, 0 = none. Returned as CV_32SC1 with the same values.
absl::StatusOr<cv::Mat> LabelsFromGreyImage(const cv::Mat& grey);

// Auto-detects by type: 1 channel (8 or 16 bit) -> LabelsFromGreyImage;
// 3 or 4 channels of 8 bit -> LabelsFromColorImage(image, 0); anything else
// (e.g. 16-bit colour, float) is InvalidArgument. Decode files with
// cv::IMREAD_UNCHANGED so that a 16-bit label PNG keeps its depth.
absl::StatusOr<cv::Mat> LabelsFromImage(const cv::Mat& image);

}  // namespace seekmap::rooms

#endif  // SEEKMAP_CORE_ROOMS_ROOM_LABELS_H_
