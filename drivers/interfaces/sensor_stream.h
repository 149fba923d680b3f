#ifndef SEEKMAP_DRIVERS_INTERFACES_SENSOR_STREAM_H_
#define SEEKMAP_DRIVERS_INTERFACES_SENSOR_STREAM_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/sensors/sensor_types.h"
#include "drivers/interfaces/device.h"

namespace seekmap::drivers {

enum class StreamState { kIdle, kRunning, kFinished, kFailed };
const char* StreamStateName(StreamState state);

// What a sensor stream reports about the data it delivered; the daemon's
// status shows it as the source.
struct StreamStatus {
  // What the stream plays, for people: a log's path, a simulated world.
  std::string description;
  StreamState state = StreamState::kIdle;
  // [0, 1]: how far a recorded or simulated run is (0 when unknown, live).
  double fraction = 0.0;
  uint64_t messages = 0;
  uint64_t laser_scans = 0;
  uint64_t odometry_readings = 0;
  // Input lines, telegrams or frames refused and passed over.
  uint64_t skipped = 0;
  // Recorded or simulated seconds per wall second (0: live or flat out).
  double speed = 0.0;
  // Sensor time of the newest message and the run's length, seconds (0 when
  // unknown).
  double time_s = 0.0;
  double duration_s = 0.0;
  // "FILE:LINE: what" or the device's error when state == kFailed.
  std::string error;
};

// Where laser scans and odometry come from: the sensor-intake loop polls
// every stream of the device set each cycle and queues what it gets for the
// mapping loop. One stream may carry the data of several devices (a replay
// carries the log's scans and odometry in their recorded order; the
// simulator its laser's and base's in simulation order).
//
// Thread-safety: Read and status() belong to the intake loop's thread (the
// runtime publishes the status for others).
class SensorStreamInterface {
 public:
  SensorStreamInterface() = default;
  SensorStreamInterface(const SensorStreamInterface&) = delete;
  SensorStreamInterface& operator=(const SensorStreamInterface&) = delete;
  virtual ~SensorStreamInterface() = default;

  // Appends the messages due at `now`, oldest first, at most `max_messages`
  // (the consumer's free queue space: a replay at speed 0 waits for it).
  // Never blocks for long: it runs inside a real-time loop cycle. Delivers
  // nothing while its devices are not active.
  virtual void Read(SteadyTime now, size_t max_messages,
                    std::vector<sensors::SensorMessage>* out) = 0;
  virtual StreamStatus status() const = 0;
};

}  // namespace seekmap::drivers

#endif  // SEEKMAP_DRIVERS_INTERFACES_SENSOR_STREAM_H_
