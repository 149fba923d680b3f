#ifndef SEEKMAP_DRIVERS_INTERFACES_DEVICE_SET_H_
#define SEEKMAP_DRIVERS_INTERFACES_DEVICE_SET_H_

#include <memory>
#include <string>
#include <vector>

#include "drivers/interfaces/camera.h"
#include "drivers/interfaces/laser_scanner.h"
#include "drivers/interfaces/mobile_base.h"
#include "drivers/interfaces/pan_tilt_zoom.h"
#include "drivers/interfaces/sensor_stream.h"

namespace seekmap::drivers {

// The devices the daemon runs with, as one configured source made them
// (daemon/config's factory): each slot may be empty (a replay has no camera;
// "none" has nothing).
struct DeviceSet {
  // "none", "replay", "sim", "robot".
  std::string kind = "none";
  // For people: "replaying intel.clf at 10x", "simulating the built-in flat".
  std::string description;
  std::unique_ptr<LaserScannerInterface> laser;
  std::unique_ptr<MobileBaseInterface> base;
  std::unique_ptr<PanTiltZoomInterface> ptz;
  std::unique_ptr<CameraInterface> camera;

  // The distinct streams of the laser and the base (one when they share it),
  // laser's first.
  std::vector<SensorStreamInterface*> Streams() const;
  // The devices present, in the order laser, base, pan-tilt-zoom, camera.
  std::vector<DeviceInterface*> Devices() const;
};

}  // namespace seekmap::drivers

#endif  // SEEKMAP_DRIVERS_INTERFACES_DEVICE_SET_H_
