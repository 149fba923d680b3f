#ifndef SEEKMAP_CORE_SLAM_LOCAL_SLAM_H_
#define SEEKMAP_CORE_SLAM_LOCAL_SLAM_H_

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/rigid2.h"
#include "core/sensors/sensor_types.h"
#include "core/slam/id.h"
#include "core/slam/motion_filter.h"
#include "core/slam/odometry_buffer.h"
#include "core/slam/range_data.h"
#include "core/slam/real_time_correlative_scan_matcher.h"
#include "core/slam/scan_refiner.h"
#include "core/slam/submap.h"

namespace seekmap::slam {

struct LocalSlamOptions {
  RangeDataOptions range_data;
  // Run the correlative matcher before refinement (Cartographer's
  // use_online_correlative_scan_matching; needed with Intel's odometry).
  bool use_correlative_scan_matcher = true;
  RealTimeCorrelativeScanMatcherOptions correlative_scan_matcher;
  ScanRefinerOptions scan_refiner;
  // Regularize the refinement towards the odometry prediction (Cartographer
  // does, for translation) instead of towards the correlative match.
  bool regularize_towards_prediction = false;
  MotionFilterOptions motion_filter;
  SubmapOptions submaps;

  // False with a message naming the offending field otherwise.
  bool IsValid(std::string* error) const;
};

// A scan that was inserted into submaps: what the global layer optimizes.
struct Node {
  NodeId id;
  double timestamp_s = 0.0;
  std::string timestamp_text;
  // Robot (tracking frame) pose in the local SLAM frame.
  Rigid2 local_pose;
  // Voxel-filtered range data in the tracking frame.
  RangeData range_data;
  // The sparser cloud used for scan matching, tracking frame.
  PointCloud matching_points;
};

struct InsertionResult {
  NodeId node_id;
  // Submaps the scan went into, oldest first.
  std::vector<SubmapId> insertion_submaps;
  // Set when this insertion finished a submap (its grid is now final).
  std::optional<SubmapId> finished_submap;
};

struct LocalSlamResult {
  double timestamp_s = 0.0;
  std::string timestamp_text;
  // Robot pose in the local SLAM frame (the frame of the first scan).
  Rigid2 local_pose;
  // Voxel-filtered range data in the tracking frame.
  RangeData range_data;
  // Mean grid probability at the matching points for the correlative match
  // (0 when not matched: first scan, no returns or matcher disabled).
  double match_score = 0.0;
  // Set when the motion filter let the scan into the submaps.
  std::optional<InsertionResult> insertion;
};

// Local 2D SLAM (Hess et al. 2016, Sec. IV): for each scan, predict the
// pose from odometry, match it against the oldest active submap
// (correlative search, Olson 2009, then continuous refinement, Sec. IV-C)
// and, if the motion filter agrees, insert it into the active submaps.
//
// Single-threaded: call from one thread.
class LocalSlam {
 public:
  // Aborts if !options.IsValid(); use Create() for a status instead.
  explicit LocalSlam(const LocalSlamOptions& options);
  static absl::StatusOr<std::unique_ptr<LocalSlam>> Create(const LocalSlamOptions& options);

  LocalSlam(const LocalSlam&) = delete;
  LocalSlam& operator=(const LocalSlam&) = delete;

  // Odometry for scans that carry no poses (RAWLASER); scans with poses
  // (FLASER, ROBOTLASER) use their own robot pose instead.
  void AddOdometry(const sensors::OdometryReading& odometry);

  // Processes one scan, in log order. Timestamps may go backwards a little
  // (intel.clf's ipc timestamps do, by up to 0.6 s): they are only used for
  // the motion filter's time limit and to interpolate AddOdometry() poses.
  // InvalidArgument for a scan that cannot be used (non-finite timestamp or
  // angles).
  absl::StatusOr<LocalSlamResult> AddScan(const sensors::LaserScan& scan);

  // Inserts a node of a finished map as it stands: `range_data` (tracking
  // frame) at `pose` (local frame), no matching, no motion filter. A map
  // that continues is first replayed through this, then Restart().
  InsertionResult InsertNode(double timestamp_s, const std::string& timestamp_text,
                             const Rigid2& pose, const RangeData& range_data);
  // The trajectory continues at `pose` (local frame), e.g. where
  // localisation found the robot in a loaded map: the active submaps are
  // finished (returned, oldest first; new scans start new submaps there)
  // and the motion since the last scan is unknown.
  std::vector<SubmapId> Restart(const Rigid2& pose);

  const Submaps& submaps() const { return submaps_; }
  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  // Aborts on an unknown id.
  const Node& node(NodeId id) const;

 private:
  LocalSlamOptions options_;
  RealTimeCorrelativeScanMatcher correlative_matcher_;
  ScanRefiner refiner_;
  MotionFilter motion_filter_;
  Submaps submaps_;
  std::deque<Node> nodes_;  // Index = NodeId::value.
  OdometryBuffer odometry_;

  int num_scans_ = 0;
  double last_time_s_ = 0.0;
  Rigid2 last_pose_;
  Rigid2 last_delta_;  // Constant-velocity fallback without odometry.
  std::optional<Rigid2> last_odometry_pose_;
};

}  // namespace seekmap::slam

#endif  // SEEKMAP_CORE_SLAM_LOCAL_SLAM_H_
