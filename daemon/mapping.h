#ifndef SEEKMAP_DAEMON_MAPPING_H_
#define SEEKMAP_DAEMON_MAPPING_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/mapping/map_builder.h"
#include "core/sensors/sensor_types.h"
#include "daemon/command_queue.h"
#include "daemon/message_queue.h"
#include "daemon/snapshot.h"

namespace seekmap::daemon {

// What the mapping loop owns and a stored map keeps: counters, the latest
// pose and the trajectory (one pose per laser scan, bounded). With a
// MapBuilder the poses are graph SLAM's; without one, odometry. The SLAM
// state itself (submaps, pose graph) is not in stored maps yet.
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
  // Sensor time of the newest integrated scan, seconds (0 before the first).
  double last_scan_time_s = 0.0;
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

  // `builder` may be null: the pose is then plain odometry.
  explicit Mapping(MessageQueue* in, MappingState initial = {},
                   std::unique_ptr<mapping::MapBuilder> builder = nullptr);

  // One loop cycle; runs on the mapping loop's thread only.
  void Cycle();

  CommandQueue<MappingState>& commands() { return commands_; }
  // The SLAM pipeline (null without one). Its AddScan/Finish belong to the
  // thread that runs Cycle().
  mapping::MapBuilder* map_builder() const { return builder_.get(); }
  // Scans the SLAM pipeline refused (bad timestamps or angles).
  uint64_t rejected_scans() const { return rejected_scans_; }
  std::shared_ptr<const MappingSnapshot> Get() const { return snapshot_.Get(); }

 private:
  void Integrate(const sensors::SensorMessage& message);

  MessageQueue* in_;
  MappingState state_;
  std::unique_ptr<mapping::MapBuilder> builder_;
  uint64_t rejected_scans_ = 0;
  double last_scan_time_s_ = 0.0;
  std::vector<sensors::SensorMessage> batch_;
  CommandQueue<MappingState> commands_{64};
  Snapshot<MappingSnapshot> snapshot_;
};

}  // namespace seekmap::daemon

#endif  // SEEKMAP_DAEMON_MAPPING_H_
