#ifndef SEEKMAP_CORE_VISION_ZOOM_PLANNER_H_
#define SEEKMAP_CORE_VISION_ZOOM_PLANNER_H_

// Zoom planning (seed section 4.3): after the detector has put hypotheses
// (image points) into the wide view, the pan-tilt-zoom camera looks closer.
// With zoom factor z the camera sees a window of (width / z) x (height / z) of
// the wide image; the planner chooses the fewest such windows that cover all
// hypotheses, hypotheses of different objects sharing a window, and the zoom
// levels worth taking from the laser range towards the hypotheses.
//
// Pure, no OpenCV: image coordinates in pixels of the wide view, x right,
// y down, origin at the top-left corner.

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace seekmap::vision {

struct ZoomHypothesis {
  double x = 0.0, y = 0.0;  // pixels of the wide view, inside [0, width] x [0, height]
  int object_id = 0;
  double score = 0.0;
  // Laser range towards the hypothesis (for the zoom level), metres; only
  // read by PlanZoomSteps.
  double range_m = 0.0;
};

inline constexpr int kMaxZoomHypotheses = 100;

struct ZoomWindow {
  // Window of the wide view, inside the image: [x0, x0 + width] x [y0, y0 + height].
  double x0 = 0.0, y0 = 0.0, width = 0.0, height = 0.0;
  // Where to point the camera: the window centre.
  double center_x() const { return x0 + width / 2; }
  double center_y() const { return y0 + height / 2; }
  std::vector<int> hypotheses;  // indices into the input, increasing
  std::vector<int> object_ids;  // distinct ids of those hypotheses, increasing
};

// Greedy set cover (Chvatal 1979: at most H(n) = 1 + 1/2 + ... + 1/n times the
// optimum): repeatedly take the window that covers most of the remaining
// hypotheses (ties: larger summed score, then lower candidate index), remove
// them, until none remain.
// Candidate windows: left edge at the x of a hypothesis, top edge at the y of
// a hypothesis (n^2 windows), shifted to stay inside the image. This family is
// complete: any set of hypotheses one window can cover (x extent <= width / z,
// y extent <= height / z) is covered by the candidate anchored at its minimum
// x and minimum y, so the greedy choice per step is the best possible step.
// Each chosen window is then re-centred on the bounding box of what it covers
// (clamped inside the image), which keeps the cover and centres the objects.
// Cost O(n^3) time and memory for n hypotheses, meant for the tens a detector
// returns per view; more than kMaxZoomHypotheses is an error.
// Errors: zoom < 1 or not finite, image size <= 0, a hypothesis outside the
// image, too many hypotheses. Boundary points count as covered (1e-9 px
// tolerance).
absl::StatusOr<std::vector<ZoomWindow>> PlanZoomWindows(
    const std::vector<ZoomHypothesis>& hypotheses, int image_width, int image_height, double zoom);

enum class ZoomLevel {
  kFar,           // object small in the view: the lowest useful zoom
  kIntermediate,  //
  kClose,         // object large in the view: the highest zoom
};
std::string ZoomLevelName(ZoomLevel level);

struct ZoomLevelOptions {
  // Horizontal field of view of the camera at zoom 1, degrees (Sony EVI-D70
  // class PTZ cameras: about 48 deg).
  double horizontal_fov_deg = 48.0;
  // Largest optical zoom of the camera.
  double max_zoom = 18.0;
  // Typical size of a searched object, metres (kitchen objects: a cup is
  // 0.1 m, a pan 0.4 m).
  double typical_object_size_m = 0.3;
  // Fraction of the view width the object should fill at each level: at range
  // r the view is 2 r tan(fov / 2) / z wide, so
  //   zoom(level) = fill(level) * 2 r tan(fov / 2) / typical_object_size_m,
  // clamped to [1, max_zoom].
  double far_fill = 0.15;
  double intermediate_fill = 0.3;
  double close_fill = 0.6;
  // Levels whose zoom is below min_useful_zoom are not worth a camera move
  // (the wide view already shows the object that large): dropped. When every
  // level is dropped the plan is one level at zoom 1 (kClose: look as is).
  double min_useful_zoom = 1.5;
  // A level whose zoom is within this factor of the previous kept level (after
  // clamping at max_zoom, say) adds nothing: dropped.
  double min_zoom_ratio_between_levels = 1.3;
  // At or below this range no zoom at all (the object is within reach and
  // fills the wide view): one level at zoom 1.
  double no_zoom_range_m = 1.0;

  absl::Status Validate() const;
};

struct ZoomLevelChoice {
  ZoomLevel level = ZoomLevel::kClose;
  double zoom = 1.0;
};

// Zoom levels to take, far first (lowest zoom first), for a hypothesis at
// laser range `range_m`. Never empty. Error: range not finite or negative,
// invalid options.
absl::StatusOr<std::vector<ZoomLevelChoice>> SelectZoomLevels(double range_m,
                                                              const ZoomLevelOptions& options = {});

struct ZoomStep {
  ZoomLevel level = ZoomLevel::kClose;
  double zoom = 1.0;
  ZoomWindow window;
};

struct ZoomStepOptions {
  ZoomLevelOptions levels;
  // Hypotheses whose zoom for the same level differs by at most this factor
  // share a zoom step, taken at the smallest of their zooms (the wider view:
  // every object in it is still seen at >= 1 / factor of its target size).
  double merge_zoom_ratio = 1.5;
};

// The whole plan: for each level (far, intermediate, close), the hypotheses
// that want that level are grouped by zoom (merge_zoom_ratio) and each group
// is covered by PlanZoomWindows at the group's zoom. Hypotheses of several
// objects are combined in one window whenever they fit. Steps are ordered by
// level, then by zoom, then by window order.
absl::StatusOr<std::vector<ZoomStep>> PlanZoomSteps(const std::vector<ZoomHypothesis>& hypotheses,
                                                    int image_width, int image_height,
                                                    const ZoomStepOptions& options = {});

}  // namespace seekmap::vision

#endif  // SEEKMAP_CORE_VISION_ZOOM_PLANNER_H_
