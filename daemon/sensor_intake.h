#ifndef SEEKMAP_DAEMON_SENSOR_INTAKE_H_
#define SEEKMAP_DAEMON_SENSOR_INTAKE_H_

#include <chrono>
#include <memory>
#include <vector>

#include "core/sensors/sensor_source.h"
#include "daemon/message_queue.h"
#include "daemon/snapshot.h"

namespace seekmap::daemon {

// The sensor-intake loop's work: polls the active source and hands its
// messages to the mapping loop. Owns the source.
class SensorIntake {
 public:
  // `source` may be null: the daemon then has no sensor input (idle).
  SensorIntake(std::unique_ptr<sensors::SensorSourceInterface> source, MessageQueue* out);

  // One loop cycle; runs on the intake loop's thread only.
  void Cycle();

  // Latest progress of the source; any thread.
  std::shared_ptr<const sensors::SourceProgress> Progress() const { return progress_.Get(); }

 private:
  std::unique_ptr<sensors::SensorSourceInterface> source_;
  MessageQueue* out_;
  bool started_ = false;
  std::vector<sensors::SensorMessage> batch_;
  std::chrono::steady_clock::time_point last_publish_{};
  Snapshot<sensors::SourceProgress> progress_;
};

}  // namespace seekmap::daemon

#endif  // SEEKMAP_DAEMON_SENSOR_INTAKE_H_
