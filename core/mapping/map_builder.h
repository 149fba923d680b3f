#ifndef SEEKMAP_CORE_MAPPING_MAP_BUILDER_H_
#define SEEKMAP_CORE_MAPPING_MAP_BUILDER_H_

#include <atomic>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "core/common/append_only_log.h"
#include "core/common/rigid2.h"
#include "core/mapping/frozen_map.h"
#include "core/mapping/loop_closure_verification.h"
#include "core/mapping/map_consistency.h"
#include "core/mapping/occupancy_grid.h"
#include "core/pose_graph/pose_graph_optimizer.h"
#include "core/sensors/sensor_types.h"
#include "core/slam/fast_correlative_scan_matcher.h"
#include "core/slam/line_extractor.h"
#include "core/slam/local_slam.h"
#include "core/slam/scan_refiner.h"

namespace seekmap::mapping {

// Options of graph SLAM. The defaults are the system's one parameter set
// for every log (Cartographer 2D's where nothing better was measured; the
// measurements behind the others are in docs/slam.md, "The defaults").
// The daemon's configuration (block `mapping`) overrides them field by field.
struct MapBuilderOptions {
  // Local SLAM, with mapping's own choices over LocalSlamOptions' defaults:
  // hits at 0.6 (Cartographer 0.55) and the refinement regularised towards
  // the odometry prediction with translation weight 2.
  slam::LocalSlamOptions local = [] {
    slam::LocalSlamOptions o;
    o.submaps.inserter.hit_probability = 0.6;
    o.regularize_towards_prediction = true;
    o.scan_refiner.translation_weight = 2.0;
    return o;
  }();
  // Optimise the pose graph after every this many new nodes (Cartographer
  // 2D: 90). 0 = only in Finish().
  int optimize_every_n_nodes = 90;
  // Loop-closure search of a node against a finished submap (Hess et al.
  // 2016, Sec. V): branch and bound, then continuous refinement. Window
  // +-3 m / +-15 deg (Cartographer: 7 m / 30 deg).
  slam::FastCorrelativeScanMatcherOptions loop_closure_matcher = [] {
    slam::FastCorrelativeScanMatcherOptions o;
    o.linear_search_window_m = 3.0;
    o.angular_search_window_rad = 15.0 * M_PI / 180.0;
    return o;
  }();
  // The cloud branch and bound searches with, thinned from the node's range
  // data (Cartographer's loop_closure_adaptive_voxel_filter: 0.9 m, 100
  // points, 50 m); the search costs in proportion to its size. The
  // refinement after it uses the denser matching cloud.
  slam::AdaptiveVoxelFilterOptions loop_closure_voxel_filter = [] {
    slam::AdaptiveVoxelFilterOptions o;
    o.max_length_m = 0.9;
    o.min_num_points = 100;
    o.max_range_m = 50.0;
    return o;
  }();
  slam::ScanRefinerOptions loop_closure_refiner;
  // The checks a match passes before it becomes a loop closure, and the
  // check every closure passes after each optimisation.
  LoopClosureVerificationOptions verification;
  // How the map's consistency is measured where it is reported (the
  // daemon's status, seekmap-eval slam); MapBuilder itself does not use it.
  MapConsistencyOptions consistency;
  // Only submaps whose origin is within this distance of the node's current
  // global estimate are searched (Cartographer: 15 m).
  double max_constraint_distance_m = 15.0;
  // Fraction of (node, submap) pairs searched (Cartographer: 0.3), drawn by
  // a seeded generator so that runs repeat.
  double sampling_ratio = 0.1;
  // Square-root information weights (residual multipliers) of the graph's
  // constraints, as Cartographer's *_weight options.
  double intra_submap_translation_weight = 5e2;
  double intra_submap_rotation_weight = 1.6e3;
  double loop_closure_translation_weight = 1.1e4;
  double loop_closure_rotation_weight = 1e5;
  // Between consecutive nodes: their relative local SLAM pose
  // (Cartographer: 1e5 each).
  double local_pose_translation_weight = 1e4;
  double local_pose_rotation_weight = 1e4;
  // Shape the translational information of a loop closure by the
  // refinement's occupied-space Hessian: the best-constrained direction
  // gets loop_closure_translation_weight^2, a weaker one proportionally
  // less (never below min_information_ratio of it). A scan in a corridor
  // then pins the across-corridor offset but hardly the along-corridor
  // one, where B&B's best cell is arbitrary (on intel.clf such matches,
  // 1-3 m off along the corridor at the start of the log, kept the loop
  // from closing). False = isotropic, as Cartographer.
  bool loop_closure_information_from_hessian = true;
  double min_information_ratio = 1e-2;
  // Upper bound on the memory of branch-and-bound precomputation grids
  // (7 byte grids per finished submap); the least recently searched
  // submaps' grids are dropped and rebuilt when searched again (a few ms).
  size_t max_matcher_cache_bytes = size_t{256} << 20;
  // Lines extracted from each inserted scan (kept with the map).
  bool extract_lines = true;
  slam::LineExtractorOptions line_extractor;
  // Huber scale on loop closures, in whitened residual units (Cartographer: 1e1).
  double huber_scale = 1e1;
  pose_graph::PoseGraphOptimizerOptions optimizer;

  bool IsValid(std::string* error) const;
};

// A robot pose for one laser scan.
struct TrajectoryPose {
  double timestamp_s = 0.0;
  std::string timestamp_text;
  Rigid2 pose;
};

struct MapBuilderStats {
  int scans = 0;
  int nodes = 0;
  int submaps = 0;
  int finished_submaps = 0;
  int loop_closure_searches = 0;
  // Matches that became loop closures (including those dropped later).
  int loop_closures = 0;
  // Matches refused by the drift gate and for lack of corroboration.
  int loop_closures_rejected_drift = 0;
  int loop_closures_rejected_uncorroborated = 0;
  // Closures switched off after an optimisation as inconsistent with the
  // rest of the map.
  int loop_closures_dropped = 0;
  int optimizations = 0;
  double optimization_seconds = 0.0;
  double loop_closure_seconds = 0.0;
  // Memory: finished submap grids and the B&B precomputation cache.
  size_t finished_submap_bytes = 0;
  size_t matcher_cache_bytes = 0;
  int matcher_builds = 0;
};

// A branch-and-bound match of a node against a finished submap and what
// verification made of it.
struct LoopClosureRecord {
  enum class Outcome { kAccepted, kRejectedDrift, kRejectedUncorroborated, kDropped };
  int node = 0;    // index in insertion order
  int submap = 0;  // id
  double score = 0.0;
  // The correction the match asked for: the refined match in the frame of
  // the node's estimate in the submap when it was searched.
  Rigid2 innovation;
  // Travel between node and submap in the travel graph (drift gate's L).
  double travel_m = 0.0;
  Outcome outcome = Outcome::kAccepted;
};

// What the map keeps of a scan that local SLAM inserted (a node): its time,
// local pose and range data (tracking frame, voxel filtered) and its lines.
// Immutable once appended.
struct MapNode {
  double timestamp_s = 0.0;
  Rigid2 local_pose;
  slam::RangeData range_data;
  std::vector<slam::LineSegment> lines;  // tracking frame
};

// One integrated scan: its time and local pose, and the newest node at or
// before it (-1: none yet), whose correction takes it to the map frame.
struct ScanRecord {
  double timestamp_s = 0.0;
  std::string timestamp_text;
  Rigid2 local_pose;
  int node = -1;
};

// An immutable view of a MapBuilder's map and trajectory: the scans and
// nodes integrated when it was taken, and the local-to-map corrections of
// the last optimisation that global SLAM published before. It shares the
// builder's storage (taking one copies a few pointers) and may be read on
// any thread while the builder goes on; the heavy work (composing poses,
// copying range data, rendering) happens on the reading thread.
class MapBuilderView {
 public:
  MapBuilderView() = default;

  size_t num_scans() const { return scans_.size(); }
  size_t num_nodes() const { return nodes_.size(); }
  // Every scan's robot pose in the map frame (local pose corrected by the
  // published optimisation; nodes newer than it take its newest correction).
  std::vector<TrajectoryPose> Trajectory() const;
  // Every node at its map-frame pose with its range data, and the lines:
  // what a stored map keeps and localisation matches against. Copies the
  // range data (tens of MB for a large building).
  FrozenMap Freeze() const;
  // Every node at its map-frame pose with a pointer to its range data
  // (valid while this view lives): the input of EvaluateConsistency
  // without copying the range data.
  std::vector<ConsistencyNode> ConsistencyNodes() const;
  // The line features of every node in the map frame, in insertion order.
  std::vector<slam::LineSegment> Lines() const;
  // The occupancy grid of every node at its map-frame pose, `resolution_m`
  // per cell, cropped to the known cells (about 1 s for intel.clf's 6800
  // nodes at 0.05 m).
  OccupancyGrid RenderOccupancyGrid(double resolution_m) const;

 private:
  friend class MapBuilder;
  Rigid2 CorrectionOfNode(int node) const;

  AppendOnlyLog<ScanRecord>::View scans_;
  AppendOnlyLog<MapNode>::View nodes_;
  std::shared_ptr<const std::vector<Rigid2>> corrections_;
  slam::RangeDataInserterOptions inserter_;
};

class MapBuilder {
 public:
  using Schedule = std::function<void(std::function<void()>)>;

  static absl::StatusOr<std::unique_ptr<MapBuilder>> Create(const MapBuilderOptions& options,
                                                            Schedule schedule);
  // A builder that grows a stored map: the map's nodes become the graph's
  // first nodes, fixed where the map left them (its frame is the map
  // frame), inserted into submaps as mapping cuts a trajectory, so that
  // loop closure searches new nodes against the old map as against any
  // finished submap. Call StartAt with the robot's pose in the map before
  // the first scan. About a second per 5000 nodes (submap insertion),
  // inline: build it off any real-time loop.
  static absl::StatusOr<std::unique_ptr<MapBuilder>> CreateExtending(
      const MapBuilderOptions& options, Schedule schedule, const FrozenMap& map);
  MapBuilder(const MapBuilder&) = delete;
  MapBuilder& operator=(const MapBuilder&) = delete;
  ~MapBuilder();

  // The trajectory continues at `pose` (map frame), e.g. where localisation
  // found the robot in the map CreateExtending grew from: the next node is
  // attached to the newest one by this pose (weighted as a loop closure),
  // and new scans start new submaps.
  void StartAt(const Rigid2& pose);
  void AddOdometry(const sensors::OdometryReading& odometry);
  // Local SLAM on the scan; queues the global work it causes.
  absl::Status AddScan(const sensors::LaserScan& scan);
  // Queues a final optimisation. The caller waits for the schedule to run
  // dry before reading the final Trajectory().
  void Finish();

  // The newest scan's pose (identity before the first scan); cheap.
  Rigid2 LatestPose() const;
  MapBuilderStats Stats() const;
  // The pose graph as it stands: every node (trajectory nodes and submap
  // origins, by graph id) at its local SLAM pose (dead reckoning, before
  // any loop closure) and at its optimised pose, the enabled constraints
  // and the fixed nodes. For tools (a solver benchmark on real graphs):
  // call only when the schedule has run dry.
  struct PoseGraphExport {
    std::vector<Rigid2> local_poses;
    std::vector<Rigid2> optimized_poses;
    std::vector<pose_graph::Constraint> constraints;
    std::vector<int64_t> fixed_nodes;
  };
  PoseGraphExport ExportPoseGraph() const;
  // Every match so far, in search order, with its outcome (a copy; for
  // tests and evaluation tools).
  std::vector<LoopClosureRecord> LoopClosureRecords() const;

  // An immutable view of everything added so far (see MapBuilderView);
  // costs a few pointer copies.
  MapBuilderView View() const;
  // View().Trajectory() etc., for callers on the owner thread (tools that
  // wait for the schedule to run dry first for the final map).
  std::vector<TrajectoryPose> Trajectory() const { return View().Trajectory(); }
  OccupancyGrid RenderOccupancyGrid(double resolution_m) const {
    return View().RenderOccupancyGrid(resolution_m);
  }
  FrozenMap Freeze() const { return View().Freeze(); }
  std::vector<slam::LineSegment> Lines() const { return View().Lines(); }

 private:
  struct NodeData {
    slam::NodeId id;
    Rigid2 local_pose;
    double travel_m = 0.0;
    slam::PointCloud points;
    slam::PointCloud search_points;
    std::vector<slam::SubmapId> submaps;
    std::vector<Rigid2> submap_local_poses;
    // A stored map's node (CreateExtending): fixed, never searched.
    bool frozen = false;
    // The first node after StartAt: its link to the previous node is the
    // localised pose, weighted as a loop closure.
    bool attach = false;
  };
  struct GlobalNode {
    pose_graph::NodeId graph_id;
    Rigid2 local_pose;
    double travel_m = 0.0;           // distance travelled (local poses) up to this node
    slam::PointCloud points;         // refinement
    slam::PointCloud search_points;  // branch and bound
    std::vector<int> submaps;        // submaps it was inserted into
    bool frozen = false;
  };
  struct GlobalSubmap {
    pose_graph::NodeId graph_id;
    Rigid2 local_pose;
    const slam::Submap* submap = nullptr;  // set once finished (immutable then)
    // Built on first search; dropped by the LRU (matcher_lru_).
    std::unique_ptr<slam::FastCorrelativeScanMatcher> matcher;
    std::list<int>::iterator lru_position;
    bool frozen = false;  // made of a stored map's nodes
  };
  MapBuilder(const MapBuilderOptions& options, Schedule schedule,
             std::unique_ptr<slam::LocalSlam> local);
  void RunOrSchedule(std::function<void()> task);

  // Worker-side (serialised) work.
  void AddNodeToGraph(NodeData node);
  void OnSubmapFinished(int submap, const slam::Submap* finished);
  void TryLoopClosure(int node, int submap);
  void Optimize();
  Rigid2 GlobalPose(pose_graph::NodeId id) const;
  bool Sample();
  const slam::FastCorrelativeScanMatcher& MatcherFor(int submap);
  // Whether neighbours of node `n` agree with its match `refined` (grid
  // frame of submap `s`): LoopClosureVerificationOptions, check 2.
  bool Corroborated(int n, int s, const Rigid2& refined) const;
  bool InSubmap(int n, int s) const;
  // Switches off closures whose residual is too large; true if any was.
  bool DropInconsistentClosures();
  void RebuildTravelGraphJoins();

  const MapBuilderOptions options_;
  Schedule schedule_;
  std::unique_ptr<slam::LocalSlam> local_;
  slam::ScanRefiner loop_refiner_;

  // Caller-thread state.
  int last_node_ = -1;
  double travel_m_ = 0.0;
  std::optional<Rigid2> last_node_pose_;
  bool attach_next_ = false;  // set by StartAt until the next node
  // What the worker needs of a node local SLAM just inserted (`range_data`:
  // its tracking-frame range data); counts the travel to it.
  NodeData NodeDataFor(const slam::InsertionResult& insertion, const slam::RangeData& range_data);
  // Hands the submaps local SLAM finished to the worker.
  void ScheduleFinished(slam::SubmapId id);

  // Worker state (only touched by scheduled tasks).
  pose_graph::PoseGraphOptimizer optimizer_;
  std::vector<GlobalNode> nodes_;
  std::map<int, GlobalSubmap> submaps_;
  struct LoopClosure {
    pose_graph::ConstraintId constraint;
    int node = 0;
    int submap = 0;
    bool active = true;
    size_t record = 0;  // index in records_
  };
  std::vector<LoopClosure> loop_closures_;
  TravelGraph travel_graph_;
  std::list<int> matcher_lru_;  // submaps with a matcher, most recent first
  size_t matcher_bytes_ = 0;
  int nodes_since_optimization_ = 0;
  uint64_t sample_state_ = 0;

  // Owner-thread state, read by others through View().
  AppendOnlyLog<ScanRecord> scans_;
  AppendOnlyLog<MapNode> map_nodes_;
  // Correction local -> map per node from the last optimisation: written by
  // the worker, read by the owner (LatestPose, View).
  std::atomic<std::shared_ptr<const std::vector<Rigid2>>> corrections_{
      std::make_shared<const std::vector<Rigid2>>()};

  mutable absl::Mutex stats_mu_;
  MapBuilderStats stats_ ABSL_GUARDED_BY(stats_mu_);
  std::vector<LoopClosureRecord> records_ ABSL_GUARDED_BY(stats_mu_);
};

}  // namespace seekmap::mapping

#endif  // SEEKMAP_CORE_MAPPING_MAP_BUILDER_H_
