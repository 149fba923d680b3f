#ifndef SEEKMAP_DAEMON_MAPPING_H_
#define SEEKMAP_DAEMON_MAPPING_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/sensors/sensor_types.h"
#include "daemon/command_queue.h"
#include "daemon/message_queue.h"
#include "daemon/snapshot.h"

namespace seekmap::daemon {

// What the mapping loop owns. Until the SLAM pipeline lands this is the
// odometry trajectory (one pose per laser scan, bounded): honest dead
// reckoning, replaced by the pose graph and submaps later.
struct MappingState {
  uint64_t laser_scans = 0;
  uint64_t odometry_readings = 0;
  sensors::Pose2 pose;
  std::vector<sensors::Pose2> trajectory;
};

// Read-only view published every cycle for status calls.
struct MappingSnapshot {
  uint64_t laser_scans = 0;
  uint64_t odometry_readings = 0;
  sensors::Pose2 pose;
};

// Storage format of MappingState (the blob of a stored map).
inline constexpr uint32_t kMappingFormatVersion = 1;
std::string SerializeMappingState(const MappingState& state);
// FailedPrecondition for an unknown version or a corrupt blob. An empty
// blob of version 0 (a map that was never saved) gives an empty state.
absl::StatusOr<MappingState> ParseMappingState(uint32_t format_version, const std::string& blob);

// The mapping loop's work: consumes sensor messages, updates the state,
// runs commands from the API and publishes snapshots.
class Mapping {
 public:
  // Longest trajectory kept in the state (poses).
  static constexpr size_t kMaxTrajectory = 200000;

  explicit Mapping(MessageQueue* in, MappingState initial = {});

  // One loop cycle; runs on the mapping loop's thread only.
  void Cycle();

  CommandQueue<MappingState>& commands() { return commands_; }
  std::shared_ptr<const MappingSnapshot> Get() const { return snapshot_.Get(); }

 private:
  void Integrate(const sensors::SensorMessage& message);

  MessageQueue* in_;
  MappingState state_;
  std::vector<sensors::SensorMessage> batch_;
  CommandQueue<MappingState> commands_{64};
  Snapshot<MappingSnapshot> snapshot_;
};

}  // namespace seekmap::daemon

#endif  // SEEKMAP_DAEMON_MAPPING_H_
