#ifndef SEEKMAP_DRIVERS_INTERFACES_PAN_TILT_ZOOM_H_
#define SEEKMAP_DRIVERS_INTERFACES_PAN_TILT_ZOOM_H_

#include "absl/status/status.h"
#include "drivers/interfaces/device.h"

namespace seekmap::drivers {

// Pan (positive left) and tilt (positive up) in radians relative to the
// unit's home; zoom as a magnification factor (1 = widest).
struct PtzPose {
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
  double zoom = 1.0;
};

struct PtzLimits {
  double min_pan_rad = 0.0, max_pan_rad = 0.0;
  double min_tilt_rad = 0.0, max_tilt_rad = 0.0;
  double min_zoom = 1.0, max_zoom = 1.0;
  double max_pan_speed_radps = 0.0;
  double max_tilt_speed_radps = 0.0;
  // Zoom factor change per second (multiplicative: x2 per second = 2).
  double zoom_rate_per_s = 1.0;
};

struct PtzState {
  PtzPose pose;    // where the unit is now
  PtzPose target;  // where it was last asked to go
  bool moving = false;
};

// A pan-tilt-zoom unit (Canon VC-C4, the simulator's).
//
// Thread-safety: MoveTo and Current from any one client thread; the driver
// synchronises with whatever services the device.
class PanTiltZoomInterface : public DeviceInterface {
 public:
  virtual PtzLimits limits() const = 0;
  // Starts a move to `target` and returns at once (asynchronous; a new
  // target replaces the old). InvalidArgument outside the limits, naming the
  // axis; FailedPrecondition when not active.
  virtual absl::Status MoveTo(const PtzPose& target) = 0;
  // Where the unit is and whether it has settled.
  virtual PtzState Current() const = 0;
};

// Whether `target` is within `limits`: OK, or InvalidArgument naming the
// axis and the range ("pan_rad: 2.1 is outside -1.71..1.71").
absl::Status CheckPtzTarget(const PtzPose& target, const PtzLimits& limits);

}  // namespace seekmap::drivers

#endif  // SEEKMAP_DRIVERS_INTERFACES_PAN_TILT_ZOOM_H_
