#ifndef SEEKMAP_DAEMON_RUNTIME_MAPPER_H_
#define SEEKMAP_DAEMON_RUNTIME_MAPPER_H_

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
#include "core/common/append_only_log.h"
#include "core/mapping/frozen_map.h"
#include "core/mapping/localizer.h"
#include "core/mapping/map_builder.h"
#include "core/navgraph/nav_graph_builder.h"
#include "core/sensors/sensor_types.h"
#include "daemon/runtime/command_queue.h"
#include "daemon/runtime/map_products.h"
#include "daemon/runtime/sensor_queue.h"
#include "daemon/runtime/snapshot.h"

namespace seekmap::runtime {

// What the mapping loop owns and a stored map keeps: counters, the latest
// pose, the trajectory (one pose per laser scan, bounded), the navigation
// graph with its rooms and the SLAM map. With a MapBuilder the poses are
// graph SLAM's; with a localizer, localisation's in the loaded map;
// without either, odometry.
struct MappingState {
  uint64_t laser_scans = 0;
  uint64_t odometry_readings = 0;
  sensors::Pose2 pose;
  // Copying the state shares the log's chunks (cheap).
  AppendOnlyLog<sensors::Pose2> trajectory;
  // Always set once the Mapper owns the state (empty graph at first).
  std::optional<navgraph::NavGraphBuilder> nav;
  // The loaded map's nodes (stored maps of format 3 on; null while mapping:
  // SaveMap then takes them from the MapBuilder). Immutable, shared with
  // the localizer.
  std::shared_ptr<const mapping::FrozenMap> slam_map;
  // Runtime only, never stored: localisation in slam_map. While set the
  // mapping loop localises instead of mapping. LoadMap and start-up build it
  // off the loop (Mapper::CreateLocalizer) and swap it in with the state.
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

// What the mapping loop runs: a state and, while mapping, the SLAM
// pipeline that extends it (null: localising or odometry only).
struct MapSession {
  MappingState state;
  std::shared_ptr<mapping::MapBuilder> builder;
};

// kExtending: localised in a loaded map and mapping on in its frame
// (MapperOptions::extend_loaded_maps).
enum class MappingMode { kOdometry, kMapping, kLocalizing, kExtending };

// Read-only view published every cycle: status calls, the pose stream and
// GetTrajectory read it without asking the loop.
struct MapperStatus {
  uint64_t laser_scans = 0;
  uint64_t odometry_readings = 0;
  sensors::Pose2 pose;
  // Sensor time of the newest integrated scan, seconds (0 before the first).
  double last_scan_time_s = 0.0;
  // The newest integrated scan (null before the first): what a driving task
  // checks for obstacles.
  std::shared_ptr<const sensors::LaserScan> last_scan;
  // Room of the robot's current graph node in the mapping thread's
  // partition (invalid when none); MapProducts::RoomOf gives the room the
  // API serves.
  navgraph::RoomId current_room;
  navgraph::NodeId current_node;
  MappingMode mode = MappingMode::kOdometry;
  // While localising: whether the pose is known, and the last match score.
  bool localized = false;
  double localization_score = 0.0;
  // Pose hypotheses the localiser tracks; more than one: the pose is
  // ambiguous (look-alike places) and not localised.
  int localization_hypotheses = 0;
  // Scans the SLAM pipeline or the localizer refused (bad timestamps or
  // angles).
  uint64_t rejected_scans = 0;
  uint64_t generation = 0;
  // The state's trajectory (odometry or localised poses) and, while
  // mapping, the SLAM map and its optimised trajectory: immutable views that
  // share the loop's storage; read them on any thread.
  AppendOnlyLog<sensors::Pose2>::View trajectory;
  std::optional<mapping::MapBuilderView> slam;
};

// For a state restored from the store (start-up, LoadMap): labels are
// stored at once, the state only on SaveMap, so fresh graph-room and
// extra-room ids must start above every labelled id
// (GraphRoomIdAboveLabels, ExtraRoomIdAboveLabels). Gives the state an empty
// graph (with `nav_options`) if it has none (an unreadable state keeps its
// labels).
void RaiseRoomIdsAboveLabels(const std::vector<uint64_t>& labelled_room_ids,
                             const navgraph::NavGraphOptions& nav_options, MappingState* state);

struct MapperOptions {
  // Graph SLAM in the loop (false: odometry only).
  bool slam_enabled = true;
  mapping::MapBuilderOptions mapping;
  mapping::LocalizerOptions localizer;
  // Once the pose is found in a loaded map, map on (SLAM enabled): a
  // MapBuilder grown from the loaded map (MapBuilder::CreateExtending,
  // built on the `global` worker) takes over from the localizer at the
  // localised pose, so new space extends the map and SaveMap stores it
  // grown; the stored part stays where it was. False: localise only, the
  // loaded map never changes.
  bool extend_loaded_maps = true;
  navgraph::NavGraphOptions navgraph;
  // How often map products are rebuilt while the map changes.
  std::chrono::milliseconds products_period{2000};
  // Occupancy grid resolution of the products, metres.
  double grid_resolution_m = 0.05;
  // With a drivable base: the robot's radius plus the navigator's margin,
  // for MapProducts::clearance (the runtime sets it from its
  // NavigatorOptions); 0 = none.
  double navigation_clearance_m = 0.0;
  // A cycle integrates queued messages until this much time has passed (and
  // at most 2000 of them): the rest wait in the queue, which pushes back on
  // the source (a replay at speed 0 waits). Keeps every cycle within the
  // loop's period however fast the source runs. The runtime sets half the
  // mapping period.
  std::chrono::microseconds cycle_budget{std::chrono::milliseconds(25)};
};

// The mapping loop's owner: consumes sensor messages, runs the session's
// SLAM (or localisation), lays the navigation graph, runs commands from the
// API and publishes a MapperStatus every cycle and MapProducts from the
// products worker.
//
// Thread-safety: Cycle and everything documented "loop thread" belong to
// the mapping loop's thread (commands run there); status(), products(),
// commands(), CreateBuilder, CreateLocalizer and Retire may be called from
// any thread and never wait for the loop.
class Mapper {
 public:
  // Longest trajectory kept in the state (poses).
  static constexpr size_t kMaxTrajectory = 200000;

  using Schedule = std::function<void(std::function<void()>)>;
  // `products` (may be null: graph and rooms only, no grid, built inline)
  // runs BuildMapProducts tasks one after another off the loop; at most one
  // is pending at a time. `global` (may be null: inline) runs the
  // MapBuilders' and localizers' global work; it must be serial. `initial`
  // runs as given (SessionFor makes one).
  Mapper(const MapperOptions& options, SensorQueue* in, MapSession initial,
         Schedule products = nullptr, Schedule global = nullptr);
  ~Mapper();
  Mapper(const Mapper&) = delete;
  Mapper& operator=(const Mapper&) = delete;

  // One loop cycle; loop thread.
  void Cycle();

  CommandQueue<Mapper>& commands() { return commands_; }
  std::shared_ptr<const MapperStatus> status() const { return status_.Get(); }
  // The latest map products (grid, graph, rooms, areas); never null.
  std::shared_ptr<const MapProducts> products() const { return products_.Get(); }
  const MapperOptions& options() const { return options_; }

  // A fresh MapBuilder whose global work runs on the `global` schedule
  // (null when SLAM is disabled). Any thread.
  absl::StatusOr<std::shared_ptr<mapping::MapBuilder>> CreateBuilder() const;
  // The session that runs `state`: localisation in its SLAM map (its
  // localizer built here: slow, about a second for a building; the error
  // when the map cannot be localised in), else mapping with a fresh
  // MapBuilder (SLAM enabled) or odometry. Any thread.
  absl::StatusOr<MapSession> SessionFor(MappingState state) const;
  // A localizer for `map` whose searches run on the `global` schedule; slow
  // (renders the map). Any thread.
  absl::StatusOr<std::shared_ptr<mapping::Localizer>> CreateLocalizer(
      std::shared_ptr<const mapping::FrozenMap> map) const;
  // Releases a builder that no session runs any more on the `global`
  // schedule, after the tasks it queued there. Any thread.
  void Retire(std::shared_ptr<mapping::MapBuilder> builder) const;

  // --- loop thread (commands) ---
  // Makes `next` the running session and returns the one it replaces (for
  // an undo, or to Retire its builder). The replaced state's products are
  // dropped, even a build still running; `next`'s stored rooms are served
  // at once.
  MapSession Swap(MapSession next);
  MappingState& state() { return state_; }
  // An immutable view of the running builder's map (nullopt: not mapping).
  std::optional<mapping::MapBuilderView> SlamView() const;

 private:
  void Integrate(const sensors::SensorMessage& message);
  // Localised in a loaded map: asks the worker for a builder grown from it
  // (once per state), and takes it over once it is there.
  void MaybeExtend();
  void MaybeScheduleProducts(std::chrono::steady_clock::time_point now);
  // Publishes the MapperStatus of state_.
  void PublishStatus();
  // Publishes the products of state_ without a grid (its graph, rooms and
  // stored extra rooms) and makes state_'s generation the live one.
  void PublishInitialProducts();
  // Gives state_ a new generation and serves its stored rooms at once
  // (construction, Swap).
  void Adopt();

  const MapperOptions options_;
  SensorQueue* in_;
  MappingState state_;
  std::shared_ptr<mapping::MapBuilder> builder_;
  uint64_t rejected_scans_ = 0;
  double last_scan_time_s_ = 0.0;
  std::shared_ptr<const sensors::LaserScan> last_scan_;
  const Schedule products_schedule_;
  const Schedule global_;
  bool localized_ = false;
  double localization_score_ = 0.0;
  int localization_hypotheses_ = 0;
  // The grown builder MaybeExtend asked for, handed over by the worker
  // (which holds the lock only to store it) for the generation it was
  // asked in.
  struct Extension {
    absl::Mutex mu;
    uint64_t generation ABSL_GUARDED_BY(mu) = 0;
    std::shared_ptr<mapping::MapBuilder> builder ABSL_GUARDED_BY(mu);
    std::string error ABSL_GUARDED_BY(mu);
  };
  std::shared_ptr<Extension> extension_ = std::make_shared<Extension>();
  bool extension_requested_ = false;  // for this state
  bool extending_ = false;            // builder_ grew from the loaded map
  // Set while a products task is queued or running (cleared by the task).
  std::shared_ptr<std::atomic<bool>> products_busy_ = std::make_shared<std::atomic<bool>>(false);
  std::chrono::steady_clock::time_point last_products_{};
  uint64_t products_scans_ = UINT64_MAX;
  uint64_t products_version_ = 0;
  navgraph::RoomPartition rooms_;
  // Last generation handed to a state (MappingState::generation).
  uint64_t generations_ = 0;
  // The generation whose products may be published: a build of a replaced
  // state that finishes late is dropped, so ListRooms does not serve the
  // old map's rooms after NewMap/LoadMap. The products worker and the loop
  // share this lock (never an API thread).
  absl::Mutex publish_mu_;
  uint64_t live_generation_ ABSL_GUARDED_BY(publish_mu_) = 0;
  Snapshot<MapProducts> products_;
  std::vector<sensors::SensorMessage> batch_;
  CommandQueue<Mapper> commands_{64};
  Snapshot<MapperStatus> status_;
};

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_MAPPER_H_
