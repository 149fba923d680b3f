#ifndef SEEKMAP_DRIVERS_SIM_CAMERA_RENDERER_H_
#define SEEKMAP_DRIVERS_SIM_CAMERA_RENDERER_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "drivers/sim/object_views.h"
#include "drivers/sim/world.h"
#include "opencv2/core.hpp"

namespace seekmap::drivers::sim {

// An object standing in the world: which photographs show it, where its
// base is (metres, world frame; z = the height of what it stands on) and
// which way its front faces (radians, counter-clockwise from +x).
struct PlacedObject {
  std::shared_ptr<const ObjectViews> views;
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;
  double yaw_rad = 0.0;
};

// A pinhole camera in the world: its centre (metres), the direction of its
// optical axis (yaw counter-clockwise from +x, tilt up from the horizon,
// radians; no roll) and its horizontal field of view (radians, after zoom).
struct CameraView {
  double x_m = 0.0, y_m = 0.0, z_m = 1.0;
  double yaw_rad = 0.0;
  double tilt_rad = 0.0;
  double horizontal_fov_rad = 0.83;
  int width_px = 640;
  int height_px = 480;
};

// A camera at (x_m, y_m, z_m) whose optical axis passes through (tx_m,
// ty_m, tz_m), with the VC-C4's 47.5-degree horizontal field of view at 1x
// divided by `zoom`.
CameraView LookAt(double x_m, double y_m, double z_m, double tx_m, double ty_m, double tz_m,
                  double zoom);

struct CameraRendererOptions {
  double wall_height_m = 2.5;
  // Rays end here (the image shows the wall colour of "far").
  double max_range_m = 40.0;
  // One photograph covers this much wall horizontally (its height covers
  // the wall's height).
  double wall_tile_width_m = 3.3;
};

// Renders what a camera sees in a World: walls to wall_height_m textured
// with photographs, furniture boxes (sides and tops textured with other
// photographs), a planked floor, a ceiling, and objects as their masked
// photographs at their real size on vertical planes facing the camera (the
// view photographed from the bearing closest to the camera's). Each pixel
// takes the nearest surface along its ray (a per-pixel depth test), so
// walls and furniture occlude objects. Without textures, surfaces get flat
// colours that differ from tile to tile.
//
// The wall hits are cast once per horizontal direction of the image (at
// half a pixel's angle) on the world's grid without the furniture; boxes
// and objects are intersected exactly.
//
// Thread-safety: immutable after construction; Render from any thread.
class CameraRenderer {
 public:
  // `world` holds the walls and the furniture (as the laser sees it);
  // `furniture` tells which of its cells are furniture and how high.
  // textures: BGR photographs (any size), may be empty.
  CameraRenderer(const World& world, std::vector<Furniture> furniture,
                 std::vector<PlacedObject> objects, std::vector<cv::Mat> textures,
                 const CameraRendererOptions& options = {});

  // The image (CV_8UC3, width_px x height_px). object_ids (optional):
  // CV_8U, per pixel 1 + the index of the object seen there, 0 where none
  // is (the truth of what is visible). The object of index hidden_object
  // (if any) is left out (the picture without it, for teaching).
  cv::Mat Render(const CameraView& view, cv::Mat* object_ids = nullptr,
                 int hidden_object = -1) const;

  const std::vector<PlacedObject>& objects() const { return objects_; }
  const std::vector<Furniture>& furniture() const { return furniture_; }

 private:
  World walls_;
  std::vector<Furniture> furniture_;
  std::vector<PlacedObject> objects_;
  std::vector<cv::Mat> textures_;
  CameraRendererOptions options_;
};

// The camera's imperfections, applied in place to a rendered image: a
// Gaussian blur of blur_sigma_px (none at 0; the out-of-focus image after a
// move) and zero-mean Gaussian noise of noise_sigma grey levels, seeded.
void ApplyCameraEffects(double blur_sigma_px, double noise_sigma, uint64_t seed, cv::Mat* bgr);

}  // namespace seekmap::drivers::sim

#endif  // SEEKMAP_DRIVERS_SIM_CAMERA_RENDERER_H_
