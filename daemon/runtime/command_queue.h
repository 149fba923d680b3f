#ifndef SEEKMAP_DAEMON_RUNTIME_COMMAND_QUEUE_H_
#define SEEKMAP_DAEMON_RUNTIME_COMMAND_QUEUE_H_

#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"

namespace seekmap::runtime {

// A command posted to an owner: the poster waits on it, the owner runs it.
// A command runs at most once and only while its poster still wants it:
// Await that gives up marks it abandoned, and the owner skips abandoned
// commands. When the owner has already started a command as the poster's
// time runs out, Await waits for its end: after Await returns, the command
// either ran to completion (its result is returned) or it never runs.
template <typename R>
class CommandTicket {
 public:
  CommandTicket() = default;

 private:
  template <typename>
  friend class CommandQueue;
  template <typename T>
  friend absl::StatusOr<T> Await(CommandTicket<T>& ticket, std::chrono::milliseconds timeout,
                                 const char* owner);
  template <typename T>
  friend absl::StatusOr<T> AwaitCompletion(CommandTicket<T>& ticket);

  enum Phase : int { kQueued, kRunning, kAbandoned };
  struct Shared {
    std::atomic<int> phase{kQueued};
    std::promise<absl::StatusOr<R>> promise;
  };
  std::shared_ptr<Shared> shared_;
  std::future<absl::StatusOr<R>> future_;
};

// Commands from API threads to the real-time loop that owns a `State`:
// API threads Post a function and Await its ticket; the owning loop runs
// queued commands in Drain, between its own work. Drain never blocks: when
// an API thread holds the queue lock it returns and tries next cycle.
//
// A command that the owner has not run when the queue is closed (at
// shutdown) completes with Unavailable. Commands must capture by value: a
// poster that timed out has gone.
//
// Thread-safety: Post and Close from any thread; Drain from the owner.
template <typename State>
class CommandQueue {
 public:
  explicit CommandQueue(size_t capacity) : capacity_(capacity) {}

  // Queues `fn`. The ticket completes with ResourceExhausted when the queue
  // is full and Unavailable when it is closed. `Admission::kAlways` queues
  // past the capacity (for undoing a half-done change, which must not be
  // refused): only a closed queue refuses it.
  enum class Admission { kBounded, kAlways };
  template <typename R>
  CommandTicket<R> Post(std::function<absl::StatusOr<R>(State&)> fn,
                        Admission admission = Admission::kBounded) {
    CommandTicket<R> ticket;
    auto shared = std::make_shared<typename CommandTicket<R>::Shared>();
    ticket.shared_ = shared;
    ticket.future_ = shared->promise.get_future();
    absl::MutexLock lock(&mu_);
    if (closed_) {
      shared->promise.set_value(absl::UnavailableError("the daemon is shutting down"));
    } else if (admission == Admission::kBounded && queue_.size() >= capacity_) {
      shared->promise.set_value(
          absl::ResourceExhaustedError("too many pending commands; retry later"));
    } else {
      queue_.push_back(Pending{
          [fn = std::move(fn), shared](State& s) {
            int queued = CommandTicket<R>::kQueued;
            if (!shared->phase.compare_exchange_strong(queued, CommandTicket<R>::kRunning)) {
              // Abandoned by its poster: never runs.
              shared->promise.set_value(absl::CancelledError("abandoned before it ran"));
              return;
            }
            shared->promise.set_value(fn(s));
          },
          [shared] {
            shared->promise.set_value(absl::UnavailableError("the daemon is shutting down"));
          }});
    }
    return ticket;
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

// Waits up to `timeout` for the command. If it has not started by then it
// is abandoned (it will never run) and Unavailable is returned; if it is
// running, its end is awaited.
template <typename R>
absl::StatusOr<R> Await(CommandTicket<R>& ticket, std::chrono::milliseconds timeout,
                        const char* owner) {
  if (ticket.future_.wait_for(timeout) != std::future_status::ready) {
    int queued = CommandTicket<R>::kQueued;
    if (ticket.shared_->phase.compare_exchange_strong(queued, CommandTicket<R>::kAbandoned)) {
      return absl::UnavailableError(absl::StrCat("the ", owner, " loop did not answer within ",
                                                 timeout.count(), " ms (the command was dropped)"));
    }
  }
  return ticket.future_.get();
}

// Waits for the command however long it takes: for commands that must not be
// dropped (undoing a half-done change; post them with Admission::kAlways).
// Returns early only when the queue is closed (Unavailable).
template <typename R>
absl::StatusOr<R> AwaitCompletion(CommandTicket<R>& ticket) {
  return ticket.future_.get();
}

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_COMMAND_QUEUE_H_
