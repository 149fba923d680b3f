#ifndef SEEKMAP_DAEMON_CONVERT_CONFIG_H_
#define SEEKMAP_DAEMON_CONVERT_CONFIG_H_

#include "daemon/runtime/runtime.h"
#include "drivers/replay/carmen_replay.h"
#include "drivers/sim/simulator.h"
#include "seekmap/v1/daemon_config.pb.h"

// The configuration's blocks (validated by daemon/config) to the runtime's
// and the drivers' options.
namespace seekmap::convert {

// Loops and the Mapper's options; the option blocks must be valid
// (config::ParseConfig checked them).
runtime::RuntimeOptions ToRuntimeOptions(const v1::DaemonConfig& config);
drivers::CarmenReplayOptions ToReplayOptions(const v1::ReplayConfig& replay);
drivers::SimulatorOptions ToSimulatorOptions(const v1::SimulatorConfig& sim);

}  // namespace seekmap::convert

#endif  // SEEKMAP_DAEMON_CONVERT_CONFIG_H_
