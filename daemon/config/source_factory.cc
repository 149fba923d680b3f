#include "daemon/config/source_factory.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "daemon/convert/config.h"
#include "daemon/runtime/tasks/coverage_tour_task.h"
#include "drivers/replay/replay_devices.h"
#include "drivers/sim/simulator.h"

namespace seekmap::config {

absl::StatusOr<Source> CreateSource(const v1::DaemonConfig& config) {
  Source source;
  switch (config.source_case()) {
    case v1::DaemonConfig::kReplay: {
      const drivers::CarmenReplayOptions options = convert::ToReplayOptions(config.replay());
      source.devices = drivers::CreateReplayDevices(options);
      source.summary = absl::StrCat("replaying ", options.path, " at ", options.speed, "x");
      return source;
    }
    case v1::DaemonConfig::kSim: {
      const drivers::SimulatorOptions options = convert::ToSimulatorOptions(config.sim());
      std::shared_ptr<drivers::Simulator> simulator;
      source.devices = drivers::CreateSimulatorDevices(options, &simulator);
      source.tasks.push_back(std::make_unique<runtime::CoverageTourTask>(
          simulator, source.devices.base.get(), options.explorer,
          /*end_scenario=*/!config.sim().continue_after_tour()));
      source.summary =
          absl::StrCat("simulating ",
                       options.floor_plan_path.empty() ? std::string("the built-in flat")
                                                       : options.floor_plan_path,
                       " at ", options.speed, "x");
      return source;
    }
    case v1::DaemonConfig::kRobot:
      return absl::UnimplementedError(
          "robot: the hardware drivers (SICK LMS200, P2OS base, VC-C4, V4L2) are not in this "
          "build yet; use replay or sim");
    case v1::DaemonConfig::kNone:
    case v1::DaemonConfig::SOURCE_NOT_SET:
      source.summary = "no sensor source (pass --replay FILE, or drop --no-sim)";
      return source;
  }
  return source;
}

}  // namespace seekmap::config
