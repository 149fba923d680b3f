#ifndef SEEKMAP_DAEMON_RUNTIME_SENSOR_QUEUE_H_
#define SEEKMAP_DAEMON_RUNTIME_SENSOR_QUEUE_H_

#include <deque>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "core/sensors/sensor_types.h"

namespace seekmap::runtime {

// Bounded hand-over of sensor messages from the intake loop to the mapping
// loop. Both sides are real-time loops; the lock is held only to move
// elements. A full queue pushes back on the source (replays wait; live
// drivers drop and count, later).
class SensorQueue {
 public:
  explicit SensorQueue(size_t capacity) : capacity_(capacity) {}

  size_t FreeSpace() const {
    absl::MutexLock lock(&mu_);
    return capacity_ - queue_.size();
  }
  // Moves all of `batch` in (the producer asked FreeSpace first).
  void PushAll(std::vector<sensors::SensorMessage>* batch) {
    absl::MutexLock lock(&mu_);
    for (auto& m : *batch) queue_.push_back(std::move(m));
    batch->clear();
  }
  // Moves up to `max` messages out, oldest first.
  void PopUpTo(size_t max, std::vector<sensors::SensorMessage>* out) {
    absl::MutexLock lock(&mu_);
    while (max-- > 0 && !queue_.empty()) {
      out->push_back(std::move(queue_.front()));
      queue_.pop_front();
    }
  }

 private:
  const size_t capacity_;
  mutable absl::Mutex mu_;
  std::deque<sensors::SensorMessage> queue_ ABSL_GUARDED_BY(mu_);
};

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_SENSOR_QUEUE_H_
