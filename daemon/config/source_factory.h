#ifndef SEEKMAP_DAEMON_CONFIG_SOURCE_FACTORY_H_
#define SEEKMAP_DAEMON_CONFIG_SOURCE_FACTORY_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "daemon/runtime/tasks/task.h"
#include "drivers/interfaces/device_set.h"
#include "seekmap/v1/daemon_config.pb.h"

namespace seekmap::config {

// What a configured source gives the runtime: its devices and the tasks
// that come with it (the simulator's coverage tour).
struct Source {
  drivers::DeviceSet devices;
  std::vector<std::unique_ptr<runtime::TaskInterface>> tasks;
  // For the log: "replaying intel.clf at 10x".
  std::string summary;
};

// The one place that turns DaemonConfig's `source` into devices (nothing
// is opened yet: Runtime::Create configures them, and reports what fails).
// UNIMPLEMENTED for `robot` until the hardware drivers exist.
absl::StatusOr<Source> CreateSource(const v1::DaemonConfig& config);

}  // namespace seekmap::config

#endif  // SEEKMAP_DAEMON_CONFIG_SOURCE_FACTORY_H_
