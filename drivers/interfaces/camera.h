#ifndef SEEKMAP_DRIVERS_INTERFACES_CAMERA_H_
#define SEEKMAP_DRIVERS_INTERFACES_CAMERA_H_

#include <cstdint>
#include <memory>

#include "drivers/interfaces/device.h"
#include "drivers/interfaces/pan_tilt_zoom.h"
#include "opencv2/core.hpp"

namespace seekmap::drivers {

struct CameraSpec {
  int width_px = 0;
  int height_px = 0;
  // Horizontal field of view at zoom 1.
  double horizontal_fov_rad = 0.0;
  double frame_rate_hz = 0.0;
};

// One captured image and what is known of how it was taken.
struct CameraFrame {
  cv::Mat bgr;  // CV_8UC3, spec size
  // Sensor time of the capture (the same clock as the laser's timestamps).
  double timestamp_s = 0.0;
  uint64_t sequence = 0;
  // The pan-tilt-zoom state when the frame was taken (has_ptz false for a
  // camera without one).
  bool has_ptz = false;
  PtzState ptz;
};

// A camera (a V4L2 frame grabber, the simulator's). Frames do not travel
// through the sensor queue: a client takes the newest when it needs one.
//
// Thread-safety: LatestFrame from any thread.
class CameraInterface : public DeviceInterface {
 public:
  virtual CameraSpec spec() const = 0;
  // The newest frame; null before the first and while not active. The frame
  // is immutable and stays valid while held.
  virtual std::shared_ptr<const CameraFrame> LatestFrame() const = 0;
};

}  // namespace seekmap::drivers

#endif  // SEEKMAP_DRIVERS_INTERFACES_CAMERA_H_
