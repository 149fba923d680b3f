#ifndef SEEKMAP_DRIVERS_INTERFACES_LASER_SCANNER_H_
#define SEEKMAP_DRIVERS_INTERFACES_LASER_SCANNER_H_

#include "drivers/interfaces/device.h"
#include "drivers/interfaces/sensor_stream.h"

namespace seekmap::drivers {

// What a planar laser scanner delivers. Zero fields are unknown (a replay
// learns them from its first scan).
struct LaserSpec {
  int beams = 0;
  double angle_min_rad = 0.0;
  double angle_increment_rad = 0.0;
  double max_range_m = 0.0;
  double scan_rate_hz = 0.0;
};

// A planar laser scanner (SICK LMS200, the simulator's, a replayed log's):
// timestamped sensors::LaserScans on its stream while active.
class LaserScannerInterface : public DeviceInterface {
 public:
  virtual LaserSpec spec() const = 0;
  // The stream that carries this laser's scans (shared with other devices
  // for a replay or the simulator); lives as long as the device.
  virtual SensorStreamInterface* stream() = 0;
};

}  // namespace seekmap::drivers

#endif  // SEEKMAP_DRIVERS_INTERFACES_LASER_SCANNER_H_
