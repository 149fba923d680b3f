#ifndef SEEKMAP_CORE_SENSORS_SENSOR_SOURCE_H_
#define SEEKMAP_CORE_SENSORS_SENSOR_SOURCE_H_

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "core/sensors/sensor_types.h"

namespace seekmap::sensors {

enum class SourceState { kIdle, kRunning, kFinished, kFailed };

// What a source reports about itself; copied into the daemon's status.
struct SourceProgress {
  std::string kind;         // "none", "replay", later "sim", "robot"
  std::string description;  // e.g. the replayed file's path
  SourceState state = SourceState::kIdle;
  double fraction = 0.0;  // [0, 1]; 0 when unknown
  uint64_t messages = 0;
  uint64_t laser_scans = 0;
  uint64_t odometry_readings = 0;
  uint64_t skipped_lines = 0;
  double speed = 0.0;
  double log_time_s = 0.0;
  double log_duration_s = 0.0;
  std::string error;  // "FILE:LINE: what" when state == kFailed
};

// A source of laser scans and odometry (replay, simulator, real drivers).
//
// Thread-safety: not thread-safe. Every method is called from the one
// sensor-intake loop thread that owns the source.
class SensorSourceInterface {
 public:
  SensorSourceInterface() = default;
  SensorSourceInterface(const SensorSourceInterface&) = delete;
  SensorSourceInterface& operator=(const SensorSourceInterface&) = delete;
  virtual ~SensorSourceInterface() = default;

  // Called once, from the owning thread, before the first Poll; `now` is the
  // time pacing starts from.
  virtual void Start(std::chrono::steady_clock::time_point now) = 0;

  // Appends to `out` the messages that are due at `now`, at most
  // `max_messages` of them (the consumer's free queue space: a source that
  // runs ahead of real time, e.g. a replay at speed 0, waits for it).
  // Must return promptly: it runs inside a real-time loop cycle.
  virtual void Poll(std::chrono::steady_clock::time_point now, size_t max_messages,
                    std::vector<SensorMessage>* out) = 0;

  virtual SourceProgress Progress() const = 0;
};

}  // namespace seekmap::sensors

#endif  // SEEKMAP_CORE_SENSORS_SENSOR_SOURCE_H_
