#include "daemon/runtime/periodic_loop.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <cerrno>
#include <cstring>

namespace seekmap::runtime {
namespace {

using Clock = std::chrono::steady_clock;

int64_t ToNs(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

// steady_clock is CLOCK_MONOTONIC on Linux/libstdc++, so its time points
// can be handed to clock_nanosleep directly.
void SleepUntil(Clock::time_point t) {
  const int64_t ns = ToNs(t);
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000);
  ts.tv_nsec = static_cast<long>(ns % 1000000000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

PeriodicLoop::PeriodicLoop(std::string name, std::chrono::microseconds period,
                           std::function<void()> cycle)
    : name_(std::move(name)), period_(period), cycle_(std::move(cycle)) {}

PeriodicLoop::~PeriodicLoop() { Stop(); }

void PeriodicLoop::Start(int realtime_priority, std::string* realtime_error) {
  if (thread_.joinable()) return;
  stop_.store(false);
  last_progress_ns_.store(ToNs(Clock::now()));
  exited_ = std::make_shared<std::atomic<bool>>(false);
  thread_ = std::thread([this, exited = exited_] {
    Run();
    exited->store(true);
  });
  pthread_setname_np(thread_.native_handle(), name_.substr(0, 15).c_str());
  if (realtime_priority > 0) {
    sched_param param{};
    param.sched_priority = realtime_priority;
    const int rc = pthread_setschedparam(thread_.native_handle(), SCHED_FIFO, &param);
    if (rc != 0 && realtime_error != nullptr) {
      *realtime_error = std::string("SCHED_FIFO refused: ") + std::strerror(rc);
    }
  }
}

bool PeriodicLoop::Stop(std::chrono::milliseconds timeout) {
  stop_.store(true);
  if (!thread_.joinable()) return true;
  const auto deadline = Clock::now() + timeout;
  while (!exited_->load() && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!exited_->load()) {
    thread_.detach();
    return false;
  }
  thread_.join();
  return true;
}

void PeriodicLoop::Run() {
  Clock::time_point release = Clock::now();
  while (!stop_.load(std::memory_order_relaxed)) {
    cycle_();
    const Clock::time_point end = Clock::now();
    const auto latency = std::chrono::duration_cast<std::chrono::microseconds>(end - release);
    const auto latency_us = static_cast<uint64_t>(std::max<int64_t>(0, latency.count()));
    last_latency_us_.store(latency_us, std::memory_order_relaxed);
    if (latency_us > max_latency_us_.load(std::memory_order_relaxed)) {
      max_latency_us_.store(latency_us, std::memory_order_relaxed);
    }
    release += period_;
    if (end > release) {
      misses_.fetch_add(1, std::memory_order_relaxed);
      // Skip the releases that passed while this cycle overran.
      const auto behind = (end - release) / period_;
      release += period_ * (behind + 1);
    }
    cycles_.fetch_add(1, std::memory_order_relaxed);
    last_progress_ns_.store(ToNs(end), std::memory_order_release);
    SleepUntil(release);
  }
}

LoopStats PeriodicLoop::Stats(Clock::time_point now,
                              std::chrono::microseconds stall_timeout) const {
  LoopStats s;
  s.name = name_;
  s.period = period_;
  s.last_latency_us = last_latency_us_.load(std::memory_order_relaxed);
  s.max_latency_us = max_latency_us_.load(std::memory_order_relaxed);
  s.cycles = cycles_.load(std::memory_order_relaxed);
  s.deadline_misses = misses_.load(std::memory_order_relaxed);
  const int64_t since_ns = ToNs(now) - last_progress_ns_.load(std::memory_order_acquire);
  s.healthy =
      thread_.joinable() && !stop_.load() &&
      since_ns < std::chrono::duration_cast<std::chrono::nanoseconds>(stall_timeout).count();
  return s;
}

}  // namespace seekmap::runtime
