#ifndef SEEKMAP_DRIVERS_REPLAY_REPLAY_DEVICES_H_
#define SEEKMAP_DRIVERS_REPLAY_REPLAY_DEVICES_H_

#include "drivers/interfaces/device_set.h"
#include "drivers/replay/carmen_replay.h"

namespace seekmap::drivers {

// The devices of a replayed CARMEN log: a laser scanner and a mobile base
// that share one CarmenReplay stream, so the log's order of scans and
// odometry reaches mapping as recorded. The base is not drivable
// (SetVelocity is FailedPrecondition: a log cannot be steered).
//
// Configure (of either device) opens the log; its errors name the path
// (CarmenReplay::Open). Activate (of either) starts the pacing. The stream
// delivers scans while the laser is active and odometry while the base is
// (FLASER/ROBOTLASER scans carry odometry and count as the laser's).
// Health: "laser"/"base", driver "replay", counters of the stream, level
// kError with the stream's error once it failed.
DeviceSet CreateReplayDevices(const CarmenReplayOptions& options);

}  // namespace seekmap::drivers

#endif  // SEEKMAP_DRIVERS_REPLAY_REPLAY_DEVICES_H_
