#ifndef SEEKMAP_DAEMON_RUNTIME_SERIAL_WORKER_H_
#define SEEKMAP_DAEMON_RUNTIME_SERIAL_WORKER_H_

#include <deque>
#include <functional>
#include <string>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"

namespace seekmap::runtime {

// One background thread running tasks in submission order: the executor
// for work a real-time loop hands off (global SLAM). Not a real-time loop:
// its tasks may take long.
//
// Thread-safety: Schedule and WaitIdle from any thread. Schedule holds the
// lock only to append to the queue (never while a task runs), so a real-time
// loop that schedules waits at most for another thread's append.
class SerialWorker {
 public:
  explicit SerialWorker(std::string name) : thread_([this] { Run(); }) {
    pthread_setname_np(thread_.native_handle(), name.substr(0, 15).c_str());
  }
  SerialWorker(const SerialWorker&) = delete;
  SerialWorker& operator=(const SerialWorker&) = delete;
  // Lets the running task finish, joins, then drops the queued ones (after
  // the join: dropping a task may release what the running one still used).
  // Callers that need every task run call WaitIdle() first.
  ~SerialWorker() {
    std::deque<std::function<void()>> dropped;
    {
      absl::MutexLock lock(&mu_);
      stop_ = true;
      dropped.swap(tasks_);
    }
    thread_.join();
  }

  void Schedule(std::function<void()> task) {
    absl::MutexLock lock(&mu_);
    tasks_.push_back(std::move(task));
  }
  // Blocks until every task scheduled so far has run.
  void WaitIdle() {
    absl::MutexLock lock(&mu_);
    mu_.Await(absl::Condition(
        +[](SerialWorker* w)
             ABSL_EXCLUSIVE_LOCKS_REQUIRED(w->mu_) { return w->tasks_.empty() && !w->busy_; },
        this));
  }
  // Tasks waiting (not counting the running one).
  size_t Pending() const {
    absl::MutexLock lock(&mu_);
    return tasks_.size();
  }

 private:
  void Run() {
    while (true) {
      std::function<void()> task;
      {
        absl::MutexLock lock(&mu_);
        mu_.Await(absl::Condition(
            +[](SerialWorker* w)
                 ABSL_EXCLUSIVE_LOCKS_REQUIRED(w->mu_) { return w->stop_ || !w->tasks_.empty(); },
            this));
        if (tasks_.empty()) return;  // stop_ and drained
        task = std::move(tasks_.front());
        tasks_.pop_front();
        busy_ = true;
      }
      task();
      absl::MutexLock lock(&mu_);
      busy_ = false;
    }
  }

  mutable absl::Mutex mu_;
  std::deque<std::function<void()>> tasks_ ABSL_GUARDED_BY(mu_);
  bool busy_ ABSL_GUARDED_BY(mu_) = false;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  std::thread thread_;
};

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_SERIAL_WORKER_H_
