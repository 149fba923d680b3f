#ifndef SEEKMAP_DAEMON_COMMAND_QUEUE_H_
#define SEEKMAP_DAEMON_COMMAND_QUEUE_H_

#include <deque>
#include <functional>
#include <future>
#include <memory>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"

namespace seekmap::daemon {

// Commands from API threads to the real-time loop that owns a `State`.
// API threads Post a function and wait on its future; the owning loop runs
// queued commands in Drain, between its own work. Drain never blocks: when
// an API thread holds the queue lock it returns and tries next cycle.
//
// A command that the owner has not run yet when the queue is closed (at
// shutdown) completes with Unavailable. Commands must capture by value:
// the API thread may give up waiting (timeout) before the command runs.
template <typename State>
class CommandQueue {
 public:
  using Command = std::function<void(State&)>;

  explicit CommandQueue(size_t capacity) : capacity_(capacity) {}

  // Queues `fn` and returns a future for its result. ResourceExhausted
  // when the queue is full, Unavailable when closed.
  template <typename R>
  std::future<absl::StatusOr<R>> Post(std::function<absl::StatusOr<R>(State&)> fn) {
    auto promise = std::make_shared<std::promise<absl::StatusOr<R>>>();
    std::future<absl::StatusOr<R>> future = promise->get_future();
    absl::MutexLock lock(&mu_);
    if (closed_) {
      promise->set_value(absl::UnavailableError("the daemon is shutting down"));
    } else if (queue_.size() >= capacity_) {
      promise->set_value(absl::ResourceExhaustedError("too many pending commands; retry later"));
    } else {
      queue_.push_back(
          Pending{[fn = std::move(fn), promise](State& s) { promise->set_value(fn(s)); },
                  [promise] {
                    promise->set_value(absl::UnavailableError("the daemon is shutting down"));
                  }});
    }
    return future;
  }

  // Owner side: runs up to `max` queued commands on `state`.
  void Drain(State& state, size_t max) {
    for (size_t i = 0; i < max; ++i) {
      Pending next;
      if (!mu_.TryLock()) return;
      if (queue_.empty()) {
        mu_.Unlock();
        return;
      }
      next = std::move(queue_.front());
      queue_.pop_front();
      mu_.Unlock();
      next.run(state);
    }
  }

  // Fails every pending command and refuses new ones.
  void Close() {
    std::deque<Pending> dropped;
    {
      absl::MutexLock lock(&mu_);
      closed_ = true;
      dropped.swap(queue_);
    }
    for (auto& p : dropped) p.cancel();
  }

 private:
  struct Pending {
    std::function<void(State&)> run;
    std::function<void()> cancel;
  };
  const size_t capacity_;
  absl::Mutex mu_;
  std::deque<Pending> queue_ ABSL_GUARDED_BY(mu_);
  bool closed_ ABSL_GUARDED_BY(mu_) = false;
};

// Waits for a command's result for at most `timeout`.
template <typename R>
absl::StatusOr<R> AwaitCommand(std::future<absl::StatusOr<R>>& future,
                               std::chrono::milliseconds timeout, const char* owner) {
  if (future.wait_for(timeout) != std::future_status::ready) {
    return absl::UnavailableError(std::string("the ") + owner + " loop did not answer within " +
                                  std::to_string(timeout.count()) + " ms");
  }
  return future.get();
}

}  // namespace seekmap::daemon

#endif  // SEEKMAP_DAEMON_COMMAND_QUEUE_H_
