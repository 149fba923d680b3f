#ifndef SEEKMAP_DAEMON_RUNTIME_TASKS_COVERAGE_TOUR_TASK_H_
#define SEEKMAP_DAEMON_RUNTIME_TASKS_COVERAGE_TOUR_TASK_H_

#include <memory>
#include <string>

#include "daemon/runtime/tasks/task.h"
#include "drivers/sim/coverage_tour.h"

namespace seekmap::runtime {

// The simulator's coverage tour (drivers::sim::CoverageTour) as a task: it
// drives the simulated base through its MobileBaseInterface from the task
// loop, as the search task will drive any base.
class CoverageTourTask final : public TaskInterface {
 public:
  CoverageTourTask(std::shared_ptr<drivers::Simulator> simulator,
                   drivers::MobileBaseInterface* base, drivers::sim::ExplorerOptions options,
                   bool end_scenario = true)
      : tour_(std::move(simulator), base, options, end_scenario) {}
  std::string name() const override { return "coverage_tour"; }
  void Cycle(drivers::SteadyTime now) override { tour_.Cycle(now); }
  bool finished() const override { return tour_.finished(); }

 private:
  drivers::sim::CoverageTour tour_;
};

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_TASKS_COVERAGE_TOUR_TASK_H_
