#ifndef SEEKMAP_DAEMON_RUNTIME_SNAPSHOT_H_
#define SEEKMAP_DAEMON_RUNTIME_SNAPSHOT_H_

#include <atomic>
#include <memory>

namespace seekmap::runtime {

// An immutable value published by one owner thread and read by any number
// of others without waiting for the owner: readers get a shared_ptr to a
// const T that stays valid while they hold it.
template <typename T>
class Snapshot {
 public:
  Snapshot() : value_(std::make_shared<const T>()) {}
  void Publish(std::shared_ptr<const T> value) {
    value_.store(std::move(value), std::memory_order_release);
  }
  std::shared_ptr<const T> Get() const { return value_.load(std::memory_order_acquire); }

 private:
  std::atomic<std::shared_ptr<const T>> value_;
};

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_SNAPSHOT_H_
