#ifndef SEEKMAP_DAEMON_MAPPING_H_
#define SEEKMAP_DAEMON_MAPPING_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "core/mapping/frozen_map.h"
#include "core/mapping/localizer.h"
#include "core/mapping/map_builder.h"
#include "core/navgraph/nav_graph_builder.h"
#include "core/sensors/sensor_types.h"
#include "daemon/command_queue.h"
#include "daemon/map_products.h"
#include "daemon/message_queue.h"
#include "daemon/snapshot.h"

namespace seekmap::daemon {

// What the mapping loop owns and a stored map keeps: counters, the latest
// pose, the trajectory (one pose per laser scan, bounded), the navigation
// graph with its rooms and the SLAM map. With a MapBuilder the poses are
// graph SLAM's; with a localizer, localisation's in the loaded map;
// without either, odometry.
struct MappingState {
  uint64_t laser_scans = 0;
  uint64_t odometry_readings = 0;
  sensors::Pose2 pose;
  std::vector<sensors::Pose2> trajectory;
  // Always set once the Mapping owns the state (empty graph at first).
  std::optional<navgraph::NavGraphBuilder> nav;
  // The loaded map's nodes (stored maps of format 3 on; null while mapping:
  // SaveMap then takes them from the MapBuilder). Immutable, shared with
  // the localizer.
  std::shared_ptr<const mapping::FrozenMap> slam_map;
  // Runtime only, never stored: localisation in slam_map. While set the
  // mapping loop localises instead of mapping. LoadMap and start-up build it
  // off the loop (Mapping::CreateLocalizer) and swap it in with the state.
  std::shared_ptr<mapping::Localizer> localizer;
  // Fresh extra-room ids (MapProducts) start at least here: stored with the
  // map so that an id once given to a room the map cues made is never given
  // to another after a restart or LoadMap (rooms not matched with
  // extra_room_areas get new ids; labels of the old ones stay listed,
  // unmapped). Updated from the products.
  int32_t next_extra_room_id = navgraph::kFirstExtraRoomId;
  // The extra rooms (navgraph::ExtraRoomsOnly of the products' areas) as
  // last saved or restored; null = none known. The first products built
  // from a restored state keep these rooms' ids (KeepExtraRoomIds), so a
  // label on one still names it after a restart or LoadMap. SaveMap sets it
  // from the latest products.
  std::shared_ptr<const navgraph::RoomAreas> extra_room_areas;
  // Runtime only, never stored: which state this is (0 = not yet numbered,
  // e.g. just loaded); map products of the same generation continue each
  // other's extra-room ids.
  uint64_t generation = 0;
};

// Read-only view published every cycle for status calls.
struct MappingSnapshot {
  uint64_t laser_scans = 0;
  uint64_t odometry_readings = 0;
  sensors::Pose2 pose;
  // Sensor time of the newest integrated scan, seconds (0 before the first).
  double last_scan_time_s = 0.0;
  // Room of the robot's current graph node in the mapping thread's
  // partition (invalid when none); MapProducts::RoomOf gives the room the
  // API serves.
  navgraph::RoomId current_room;
  navgraph::NodeId current_node;
  // Localising in a loaded map (else mapping or odometry only).
  bool localizing = false;
  // While localising: whether the pose is known, and the last match score.
  bool localized = false;
  double localization_score = 0.0;
};

// Storage format of MappingState (the blob of a stored map).
// Version 2 adds the navigation graph, version 3 the SLAM map; older blobs
// still load (with an empty graph, without a SLAM map).
inline constexpr uint32_t kMappingFormatVersion = 3;
std::string SerializeMappingState(const MappingState& state);
// FailedPrecondition for an unknown version or a corrupt blob. An empty
// blob of version 0 (a map that was never saved) gives an empty state.
absl::StatusOr<MappingState> ParseMappingState(uint32_t format_version, const std::string& blob);

// For a state restored from the store (start-up, LoadMap): labels are
// stored at once, the state only on SaveMap, so fresh graph-room and
// extra-room ids must start above every labelled id
// (GraphRoomIdAboveLabels, ExtraRoomIdAboveLabels). Gives the state an empty
// graph if it has none (an unreadable state keeps its labels).
void RaiseRoomIdsAboveLabels(const std::vector<uint64_t>& labelled_room_ids, MappingState* state);

// The mapping loop's work: consumes sensor messages, updates the state,
// runs commands from the API and publishes snapshots.
class Mapping {
 public:
  // Longest trajectory kept in the state (poses).
  static constexpr size_t kMaxTrajectory = 200000;

  // `builder` may be null: the pose is then plain odometry. `products`
  // (may be null: no map products) runs BuildMapProducts tasks one after
  // another off the loop; at most one is pending at a time.
  using Schedule = std::function<void(std::function<void()>)>;
  // `global` (may be null: inline) runs localizers' relocalisation
  // searches; an initial state with a slam_map and no localizer gets one.
  explicit Mapping(MessageQueue* in, MappingState initial = {},
                   std::unique_ptr<mapping::MapBuilder> builder = nullptr,
                   Schedule products = nullptr, Schedule global = nullptr);
  ~Mapping();

  // One loop cycle; runs on the mapping loop's thread only.
  void Cycle();

  CommandQueue<MappingState>& commands() { return commands_; }
  // The SLAM pipeline (null without one). Its AddScan/Finish belong to the
  // thread that runs Cycle().
  // Callable from any thread; the pointer keeps the builder alive while
  // held (StartNewMap may replace it).
  std::shared_ptr<mapping::MapBuilder> map_builder() const {
    absl::MutexLock lock(&builder_mu_);
    return builder_;
  }
  // How StartNewMap makes a fresh MapBuilder (unset: the map restarts
  // without SLAM). Set before the loop runs.
  using BuilderFactory = std::function<absl::StatusOr<std::unique_ptr<mapping::MapBuilder>>()>;
  void SetBuilderFactory(BuilderFactory factory) { builder_factory_ = std::move(factory); }
  // A new, empty map: clears the state (graph, trajectory, SLAM map,
  // localisation) and starts mapping with a fresh MapBuilder. The old
  // builder is released on the `global` schedule, after the tasks it
  // queued there. Mapping loop thread only: call from a command.
  absl::Status StartNewMap();
  // A localizer for `map` whose searches run on the `global` schedule; slow
  // (renders the map); callable from any thread.
  absl::StatusOr<std::shared_ptr<mapping::Localizer>> CreateLocalizer(
      std::shared_ptr<const mapping::FrozenMap> map) const;
  // Scans the SLAM pipeline refused (bad timestamps or angles).
  uint64_t rejected_scans() const { return rejected_scans_; }
  std::shared_ptr<const MappingSnapshot> Get() const { return snapshot_.Get(); }
  // The latest map products (grid, graph, rooms, areas); never null.
  std::shared_ptr<const MapProducts> Products() const { return products_snapshot_.Get(); }

  // How often map products are rebuilt while the map changes. Default 2 s.
  static constexpr std::chrono::milliseconds kProductsPeriod{2000};
  // Occupancy grid resolution of the products, metres.
  static constexpr double kGridResolutionM = 0.05;

 private:
  void Integrate(const sensors::SensorMessage& message);
  void MaybeScheduleProducts(std::chrono::steady_clock::time_point now);
  // Publishes the MappingSnapshot of state_ (loop thread only).
  void PublishSnapshot();

  MessageQueue* in_;
  MappingState state_;
  // Written only on the loop thread (under builder_mu_), read there
  // without the lock; other threads copy it under the lock.
  mutable absl::Mutex builder_mu_;
  std::shared_ptr<mapping::MapBuilder> builder_;
  BuilderFactory builder_factory_;
  uint64_t rejected_scans_ = 0;
  double last_scan_time_s_ = 0.0;
  Schedule products_;
  const Schedule global_;
  bool localized_ = false;
  double localization_score_ = 0.0;
  // Set while a products task is queued or running (cleared by the task).
  std::shared_ptr<std::atomic<bool>> products_busy_ = std::make_shared<std::atomic<bool>>(false);
  std::chrono::steady_clock::time_point last_products_{};
  uint64_t products_scans_ = UINT64_MAX;
  uint64_t products_version_ = 0;
  navgraph::RoomPartition rooms_;
  // Last generation handed to a state (MappingState::generation).
  uint64_t generations_ = 0;
  // The generation whose products may be published (0 while a new state has
  // none yet): a build of a replaced state that finishes late is dropped,
  // so ListRooms does not serve the old map's rooms after NewMap/LoadMap.
  absl::Mutex publish_mu_;
  uint64_t live_generation_ ABSL_GUARDED_BY(publish_mu_) = 0;
  // The loop thread's copy of live_generation_ (read without the lock).
  uint64_t loop_live_generation_ = 0;
  // Publishes the products of state_ without a grid (its graph, rooms and
  // stored extra rooms) and makes state_'s generation the live one.
  void PublishInitialProducts();
  Snapshot<MapProducts> products_snapshot_;
  std::vector<sensors::SensorMessage> batch_;
  CommandQueue<MappingState> commands_{64};
  Snapshot<MappingSnapshot> snapshot_;
};

}  // namespace seekmap::daemon

#endif  // SEEKMAP_DAEMON_MAPPING_H_
