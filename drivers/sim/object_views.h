#ifndef SEEKMAP_DRIVERS_SIM_OBJECT_VIEWS_H_
#define SEEKMAP_DRIVERS_SIM_OBJECT_VIEWS_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "opencv2/core.hpp"

namespace seekmap::drivers::sim {

// One photograph of an object as the simulated camera shows it: the masked
// crop and where it was taken from.
struct ObjectView {
  // The object's pixels, CV_8UC4 (BGR + alpha 255 inside the mask, 0
  // outside), cropped to the mask's bounding box.
  cv::Mat bgra;
  // The crop's size in the world, metres: the photograph's scale at the
  // object (from the calibration board) applied to the crop.
  double width_m = 0.0;
  double height_m = 0.0;
  // Bearing from the object to the camera, horizontal, relative to the
  // object's front (the mean bearing of all its views), radians,
  // counter-clockwise seen from above.
  double azimuth_rad = 0.0;
  // Camera elevation above the object's horizon, radians.
  double elevation_rad = 0.0;
  std::string file;  // the photograph's path
};

// An object as photographed from several viewpoints (KO8 `ko8_views`).
struct ObjectViews {
  std::string name;
  // Real size, metres ([w l h] of the .info file).
  double width_m = 0.0, length_m = 0.0, height_m = 0.0;
  std::vector<ObjectView> views;
  // Photographs left out because the calibration board was not found.
  int views_skipped = 0;

  // The view whose azimuth is closest to `azimuth_rad` (relative to the
  // front; beyond the photographed range the nearest end). views must not
  // be empty.
  const ObjectView& Closest(double azimuth_rad) const;
};

// Loads `<dir>/<name>.info` and every `<dir>/<name>_NNN.jpg` with its
// `<name>_NNN_mask.png`, and calibrates each view from the checkerboard of
// 2.2 cm squares (5 x 4 inner corners) in the photograph: the camera's pose
// relative to the board (cv::solvePnP with a nominal focal length; the
// bearing and the scale at the object do not depend on it) gives the view's
// bearing and elevation from the object and its pixels per metre. Errors
// name the file: NotFound for a missing .info or no photographs,
// InvalidArgument for an unreadable .info or image, or when no view could
// be calibrated.
absl::StatusOr<ObjectViews> LoadObjectViews(const std::string& dir, const std::string& name);

}  // namespace seekmap::drivers::sim

#endif  // SEEKMAP_DRIVERS_SIM_OBJECT_VIEWS_H_
