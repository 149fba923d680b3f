#ifndef SEEKMAP_DAEMON_RUNTIME_SENSOR_INTAKE_H_
#define SEEKMAP_DAEMON_RUNTIME_SENSOR_INTAKE_H_

#include <chrono>
#include <memory>
#include <vector>

#include "daemon/runtime/sensor_queue.h"
#include "daemon/runtime/snapshot.h"
#include "drivers/interfaces/sensor_stream.h"

namespace seekmap::runtime {

// The sensor-intake loop's work: reads every sensor stream of the device
// set and hands their messages to the mapping loop, within the queue's free
// space. Messages of one stream keep their order; those of several streams
// (a robot's laser and base) are merged by timestamp.
class SensorIntake {
 public:
  // `streams` (may be empty: no sensor input) must outlive the intake.
  SensorIntake(std::vector<drivers::SensorStreamInterface*> streams, SensorQueue* out);

  // One loop cycle at `now`; runs on the intake loop's thread only.
  void Cycle(drivers::SteadyTime now);
  void Cycle() { Cycle(std::chrono::steady_clock::now()); }

  // The streams' status, published at 10 Hz (several streams: counters
  // summed, the worst state); any thread.
  std::shared_ptr<const drivers::StreamStatus> Status() const { return status_.Get(); }

 private:
  drivers::StreamStatus Combined() const;

  std::vector<drivers::SensorStreamInterface*> streams_;
  SensorQueue* out_;
  std::vector<sensors::SensorMessage> batch_;
  std::chrono::steady_clock::time_point last_publish_{};
  Snapshot<drivers::StreamStatus> status_;
};

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_SENSOR_INTAKE_H_
