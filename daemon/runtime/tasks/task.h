#ifndef SEEKMAP_DAEMON_RUNTIME_TASKS_TASK_H_
#define SEEKMAP_DAEMON_RUNTIME_TASKS_TASK_H_

#include <memory>
#include <string>
#include <vector>

#include "drivers/interfaces/device.h"

namespace seekmap::runtime {

// Something the robot does over time through its device interfaces (the
// simulator's coverage tour now; searching rooms for objects, driving to a
// goal later): the task loop gives it a cycle at a time.
//
// Thread-safety: Cycle and finished() on the task loop's thread only.
class TaskInterface {
 public:
  virtual ~TaskInterface() = default;
  virtual std::string name() const = 0;
  // One step at `now`. Must return promptly (it runs in a real-time loop
  // cycle): commands to devices are asynchronous.
  virtual void Cycle(drivers::SteadyTime now) = 0;
  virtual bool finished() const = 0;
};

// The task loop's work: cycles every unfinished task, in order.
class TaskRunner {
 public:
  explicit TaskRunner(std::vector<std::unique_ptr<TaskInterface>> tasks)
      : tasks_(std::move(tasks)) {}
  void Cycle(drivers::SteadyTime now) {
    for (const auto& task : tasks_) {
      if (!task->finished()) task->Cycle(now);
    }
  }
  size_t size() const { return tasks_.size(); }

 private:
  std::vector<std::unique_ptr<TaskInterface>> tasks_;
};

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_TASKS_TASK_H_
