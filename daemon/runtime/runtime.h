#ifndef SEEKMAP_DAEMON_RUNTIME_RUNTIME_H_
#define SEEKMAP_DAEMON_RUNTIME_RUNTIME_H_

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "daemon/runtime/mapper.h"
#include "daemon/runtime/periodic_loop.h"
#include "daemon/runtime/sensor_intake.h"
#include "daemon/runtime/sensor_queue.h"
#include "daemon/runtime/serial_worker.h"
#include "daemon/runtime/tasks/navigator.h"
#include "daemon/runtime/tasks/search_task.h"
#include "daemon/runtime/tasks/task.h"
#include "drivers/interfaces/device_set.h"

namespace seekmap::runtime {

struct RuntimeOptions {
  std::chrono::microseconds sensor_intake_period{std::chrono::milliseconds(10)};
  std::chrono::microseconds mapping_period{std::chrono::milliseconds(50)};
  std::chrono::microseconds tasks_period{std::chrono::milliseconds(10)};
  // A loop without a completed cycle for this long is unhealthy.
  std::chrono::milliseconds stall_timeout{1000};
  // SCHED_FIFO priority of the loops (0: normal scheduling).
  int realtime_priority = 0;
  MapperOptions mapper;
  // The navigator (on the tasks loop) when the base is drivable.
  NavigatorOptions navigator;
  // The object search (on the tasks loop, its image work on the
  // search_vision worker) with the navigator, a camera and a pan-tilt-zoom
  // unit.
  SearchTaskOptions search;
};

// seekmapd's runtime: the devices, the real-time loops and the workers,
// with no transport. Loops (each a PeriodicLoop on its own thread, each the
// one owner of its state):
//   sensor_intake  reads the devices' sensor streams into the sensor queue;
//   mapping        the Mapper: SLAM or localisation, the navigation graph,
//                  the API's commands;
//   tasks          (when there are tasks or a drivable base) what drives
//                  the robot through its device interfaces: the simulator's
//                  coverage tour, then the navigator (goals in the map).
// Workers (SerialWorker, not real-time): global_slam (loop closure,
// optimisation, relocalisation) and map_products (grid, rooms). The API
// layer reads the Mapper's snapshots and posts to its command queue; it
// never takes a lock a loop waits for.
//
// Thread-safety: Create, Start and Stop from one controlling thread; the
// accessors from any thread.
class Runtime {
 public:
  // Configures every device (errors name the device) and builds the loops'
  // owners around `initial` (a state restored from the store: localised in
  // when it has a SLAM map, else mapped on; Mapper::SessionFor). Nothing
  // runs yet.
  static absl::StatusOr<std::unique_ptr<Runtime>> Create(
      const RuntimeOptions& options, drivers::DeviceSet devices,
      std::vector<std::unique_ptr<TaskInterface>> tasks, MappingState initial);
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;
  ~Runtime();

  // Activates the devices and starts the loops. A refused real-time
  // priority is logged, not fatal.
  absl::Status Start();
  // Closes the command queue, stops the loops (tasks first; the base is
  // stopped right after them) and shuts the devices down. Idempotent. False when a loop was stuck
  // in its cycle and had to be abandoned: the caller must then leave the process without running
  // destructors (std::_Exit).
  bool Stop();

  Mapper& mapper() { return *mapper_; }
  const Mapper& mapper() const { return *mapper_; }
  const SensorIntake& intake() const { return *intake_; }
  const drivers::DeviceSet& devices() const { return devices_; }
  // Null without a drivable base.
  Navigator* navigator() { return navigator_; }
  // Null without the navigator, a camera or a pan-tilt-zoom unit.
  SearchTask* search() { return search_; }
  std::vector<LoopStats> LoopStatsNow() const;
  // Names of the loops that are not healthy now (empty when all are).
  std::vector<std::string> UnhealthyLoops() const;

 private:
  explicit Runtime(const RuntimeOptions& options);

  const RuntimeOptions options_;
  // Declared in construction order; destroyed in reverse: the loops first,
  // then the workers (no task outlives what it works on), then the owners.
  drivers::DeviceSet devices_;
  SensorQueue queue_{4096};
  std::unique_ptr<SensorIntake> intake_;
  std::unique_ptr<Mapper> mapper_;
  std::unique_ptr<SerialWorker> slam_worker_;
  std::unique_ptr<SerialWorker> products_worker_;
  std::unique_ptr<SerialWorker> vision_worker_;
  std::unique_ptr<TaskRunner> tasks_;
  Navigator* navigator_ = nullptr;  // one of tasks_
  SearchTask* search_ = nullptr;    // one of tasks_
  std::vector<std::unique_ptr<PeriodicLoop>> loops_;
  bool started_ = false;
  bool stopped_ = false;
  bool clean_stop_ = true;
};

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_RUNTIME_H_
