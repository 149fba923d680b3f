#ifndef SEEKMAP_DAEMON_RUNTIME_PERIODIC_LOOP_H_
#define SEEKMAP_DAEMON_RUNTIME_PERIODIC_LOOP_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

namespace seekmap::runtime {

// Timing of a periodic loop as read by other threads.
struct LoopStats {
  std::string name;
  std::chrono::microseconds period{0};
  uint64_t last_latency_us = 0;
  uint64_t max_latency_us = 0;
  uint64_t cycles = 0;
  uint64_t deadline_misses = 0;
  bool healthy = false;
};

// One real-time loop: runs `cycle` every `period` on a thread of its own,
// released at absolute times on CLOCK_MONOTONIC (no drift). Latency of a
// cycle = end of its work - its scheduled release; a cycle that ends after
// the next release is a deadline miss, and releases missed meanwhile are
// skipped (the loop realigns instead of bursting to catch up).
//
// `cycle` must not block on the API, the disk or locks held by the API.
// Thread-safety: Start/Stop from one controlling thread; Stats from any.
class PeriodicLoop {
 public:
  PeriodicLoop(std::string name, std::chrono::microseconds period, std::function<void()> cycle);
  PeriodicLoop(const PeriodicLoop&) = delete;
  PeriodicLoop& operator=(const PeriodicLoop&) = delete;
  ~PeriodicLoop();

  // Starts the thread. With `realtime_priority` > 0 the thread asks for
  // SCHED_FIFO at that priority; if refused, it runs at normal priority and
  // `*realtime_error` (when given) receives the reason.
  void Start(int realtime_priority, std::string* realtime_error = nullptr);
  // Asks the loop to stop after its current cycle and joins it. A cycle
  // stuck for longer than `timeout` (e.g. blocked in a device read) is
  // abandoned: the thread is detached and Stop returns false; the caller
  // must then end the process without destroying what the cycle uses.
  bool Stop(std::chrono::milliseconds timeout = std::chrono::milliseconds(1000));

  // A loop is healthy while it has completed a cycle within
  // `stall_timeout` of `now` (before its first cycle: since Start).
  LoopStats Stats(std::chrono::steady_clock::time_point now,
                  std::chrono::microseconds stall_timeout) const;
  const std::string& name() const { return name_; }

 private:
  void Run();

  const std::string name_;
  const std::chrono::microseconds period_;
  const std::function<void()> cycle_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  // Set by the thread as its last action, so Stop can wait with a timeout.
  std::shared_ptr<std::atomic<bool>> exited_;
  std::atomic<uint64_t> last_latency_us_{0};
  std::atomic<uint64_t> max_latency_us_{0};
  std::atomic<uint64_t> cycles_{0};
  std::atomic<uint64_t> misses_{0};
  // steady_clock time of the last completed cycle (or Start), nanoseconds.
  std::atomic<int64_t> last_progress_ns_{0};
};

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_PERIODIC_LOOP_H_
