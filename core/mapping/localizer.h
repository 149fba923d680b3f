#ifndef SEEKMAP_CORE_MAPPING_LOCALIZER_H_
#define SEEKMAP_CORE_MAPPING_LOCALIZER_H_

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/rigid2.h"
#include "core/mapping/frozen_map.h"
#include "core/mapping/occupancy_grid.h"
#include "core/sensors/sensor_types.h"
#include "core/slam/fast_correlative_scan_matcher.h"
#include "core/slam/odometry_buffer.h"
#include "core/slam/probability_grid.h"
#include "core/slam/range_data.h"
#include "core/slam/real_time_correlative_scan_matcher.h"
#include "core/slam/scan_refiner.h"

namespace seekmap::mapping {

struct MapBuilderOptions;

// Defaults: local SLAM's (MapBuilderOptions) for everything that also
// exists while mapping, so a map is matched the way it was built.
struct LocalizerOptions {
  // FromMapping(MapBuilderOptions()).
  LocalizerOptions();
  // The defaults for a map built with `mapping`: range data, grid
  // resolution, inserter, tracking matcher and refiner are mapping's local
  // SLAM's, the relocalisation voxel filter its loop closure's, the local
  // relocalisation search its loop closure search widened to +-30 deg; the
  // global search covers the whole map and every heading.
  static LocalizerOptions FromMapping(const MapBuilderOptions& mapping);
  slam::RangeDataOptions range_data;
  // The whole map as one probability grid, rendered from the frozen nodes
  // with mapping's inserter.
  double resolution_m = 0.05;
  slam::RangeDataInserterOptions inserter;
  // Tracking: odometry prediction, correlative search in this window, then
  // refinement regularised towards the prediction (as local SLAM).
  slam::RealTimeCorrelativeScanMatcherOptions tracking_matcher;
  slam::ScanRefinerOptions refiner;
  // The score of a tracked scan is the mean map probability at those of
  // its points (at the refined pose) that fall on known map cells. A scan
  // with fewer than min_known_fraction of its points on known cells looks
  // at unmapped space (a door opened, a room never mapped): it is tracked
  // by odometry and counts neither way. Otherwise a score below
  // min_tracking_score is a bad match; after lost_after_bad_scans bad
  // matches in a row the pose is lost.
  double min_known_fraction = 0.5;
  double min_tracking_score = 0.5;
  int lost_after_bad_scans = 10;
  // Global relocalisation while lost: branch and bound over the whole map
  // and every heading (Hess et al. 2016, Sec. V-C, with the window set to
  // the map), on a scan thinned to this cloud, then refinement.
  slam::FastCorrelativeScanMatcherOptions relocalization_matcher;
  // Lost after tracking: the first searches look only this near the last
  // pose hypothesis (default loop closure's 3 m, +-30 deg), and only after
  // local_searches_before_global of them fail the whole map.
  slam::FastCorrelativeScanMatcherOptions local_relocalization_matcher;
  int local_searches_before_global = 10;
  slam::AdaptiveVoxelFilterOptions relocalization_voxel_filter;
  // Several hypotheses (look-alike places): a search (run only while no
  // hypothesis tracks well) keeps up to max_hypotheses distinct places (no two within
  // hypothesis_separation_m and hypothesis_separation_rad) that score within search_score_margin of
  // its best; every hypothesis is tracked scan by scan, and the pose counts
  // as localised only when a single one is left. A hypothesis is dropped
  // after drop_after_bad_scans bad matches in a row, or once its smoothed
  // score (exponential, weight score_smoothing for the newest scan) falls
  // drop_score_margin below the best's; two that converge within
  // merge_distance_m / merge_angle_rad become one. In a corridor that looks
  // like its neighbour both survive until the robot sees something that
  // tells them apart.
  int max_hypotheses = 6;
  // Lost after tracking, the robot is near where odometry has carried the
  // last confirmed pose: a search result farther from there than
  // lost_radius_m + lost_radius_per_m * (distance travelled since) is not a
  // hypothesis. The whole map is open only with an unknown start (or
  // after the robot travelled far enough). Intel's second half: the right
  // place in a barely mapped room scores below the parallel corridor 15 m
  // away, which without this became a confident wrong fix.
  // After open_map_after_far_searches searches in a row that found places
  // only beyond that radius, the robot was carried off (a kidnap: the
  // wheels did not turn) and the whole map is open.
  double lost_radius_m = 2.0;
  double lost_radius_per_m = 0.5;
  int open_map_after_far_searches = 10;
  double hypothesis_separation_m = 1.0;
  double hypothesis_separation_rad = 20.0 * M_PI / 180.0;
  double search_score_margin = 0.1;
  int drop_after_bad_scans = 3;
  double drop_score_margin = 0.08;
  double score_smoothing = 0.2;
  double merge_distance_m = 0.3;
  double merge_angle_rad = 5.0 * M_PI / 180.0;
  // While lost, one search per this many scans (one at a time: a search
  // still running skips the scan).
  int relocalize_every_n_scans = 5;
  // After a relocalisation the pose counts as localised once this many
  // consecutive scans tracked well (a wrong match does not survive it).
  int confirm_after_good_scans = 3;

  bool IsValid(std::string* error) const;

 private:
  // The members' own initialisers only (FromMapping fills in the rest).
  struct Uninitialized {};
  explicit LocalizerOptions(Uninitialized) {}
};

struct LocalizationResult {
  // Robot pose in the map frame (the odometry-propagated guess while lost).
  Rigid2 pose;
  // Match score of this scan (see LocalizerOptions; 0 when not matched)
  // and the fraction of its points on known map cells.
  double score = 0.0;
  double known_fraction = 0.0;
  bool localized = false;
  // Hypotheses tracked at this scan; more than one: the pose (the best
  // one's) is ambiguous and not localised.
  int hypotheses = 0;
  bool ambiguous() const { return hypotheses > 1; }
};

struct LocalizerStats {
  int scans = 0;
  int tracked_scans = 0;   // matched while localised
  int unmapped_scans = 0;  // too few points on known cells
  int times_lost = 0;
  int ambiguous_scans = 0;  // scans with more than one hypothesis
  int relocalization_searches = 0;
  int relocalizations = 0;  // searches that found a match
  double relocalization_seconds = 0.0;
};

// Localisation in a saved map (no map updates): every scan is matched
// against the map's grid from the odometry prediction, as local SLAM does
// against its submap. With no known start (or after losing track) the pose
// is found by global branch-and-bound relocalisation, run as tasks handed
// to `schedule` (a serial worker; null = inline) so that the caller's loop
// keeps its rate; the result is carried forward to the newest scan by the
// odometry since the searched scan.
//
// Thread-safety: AddScan/AddOdometry/SetPose from one thread; Stats from
// any thread. Scheduled tasks keep what they use alive (the Localizer may
// be destroyed before they run).
class Localizer {
 public:
  using Schedule = std::function<void(std::function<void()>)>;

  // InvalidArgument for bad options or a map without nodes. Renders the
  // grid and builds the search structures (about a second for intel.clf).
  static absl::StatusOr<std::unique_ptr<Localizer>> Create(const LocalizerOptions& options,
                                                           std::shared_ptr<const FrozenMap> map,
                                                           Schedule schedule);
  Localizer(const Localizer&) = delete;
  Localizer& operator=(const Localizer&) = delete;
  ~Localizer();

  void AddOdometry(const sensors::OdometryReading& odometry);
  // InvalidArgument for a scan that cannot be used (non-finite values).
  absl::StatusOr<LocalizationResult> AddScan(const sensors::LaserScan& scan);
  // A known start: the next scan is tracked from `pose` (map frame) and
  // counts as localised once it matches.
  void SetPose(const Rigid2& pose);

  // One global search for `scan` right now, on the caller's thread; the
  // refined pose and its score, or nullopt. For evaluation and tests.
  std::optional<slam::FastMatchResult> Relocalize(const sensors::LaserScan& scan) const;
  // The same search keeping the distinct places within search_score_margin
  // of the best (what a relocalisation starts its hypotheses from), best
  // first.
  std::vector<slam::FastMatchResult> RelocalizeAll(const sensors::LaserScan& scan) const;

  bool localized() const { return localized_; }
  const std::shared_ptr<const FrozenMap>& map() const { return map_; }
  // The map's occupancy grid (rendered once at Create).
  const OccupancyGrid& occupancy_grid() const { return occupancy_; }
  LocalizerStats Stats() const;

 private:
  struct Shared;
  struct Hypothesis {
    int id = 0;  // unique per localiser: tells a jump from motion
    Rigid2 pose;
    int tracked_scans = 0;  // scans matched on known cells
    int good_scans = 0;     // in a row
    int bad_scans = 0;      // in a row
    double smoothed_score = 0.0;
  };
  Localizer(const LocalizerOptions& options, std::shared_ptr<const FrozenMap> map,
            Schedule schedule, std::shared_ptr<Shared> shared);
  // `range_data` and `points` (the tracking cloud) are the scan's, as
  // AddScan computed them.
  void MaybeScheduleRelocalization(const slam::RangeData& range_data,
                                   const slam::PointCloud& points,
                                   const std::optional<Rigid2>& odometry_pose,
                                   const std::optional<Rigid2>& hypothesis);
  // Matches one hypothesis (predicted pose) against the map; false when the
  // scan looks at unmapped space (tracked by odometry).
  bool Track(const slam::PointCloud& points, Hypothesis* h, double* score, double* known_fraction);
  // Adds a hypothesis unless one is within the merge distance.
  void AddHypothesis(const Rigid2& pose);
  // Merges converged hypotheses and drops the losing ones (never the last).
  void PruneHypotheses();
  int BestHypothesis() const;

  const LocalizerOptions options_;
  std::shared_ptr<const FrozenMap> map_;
  Schedule schedule_;
  std::shared_ptr<Shared> shared_;  // grid, matcher, pending results
  OccupancyGrid occupancy_;
  slam::RealTimeCorrelativeScanMatcher tracking_matcher_;
  slam::ScanRefiner refiner_;
  slam::OdometryBuffer odometry_;

  // Caller-thread state.
  int num_scans_ = 0;
  double last_time_s_ = 0.0;
  std::optional<Rigid2> last_odometry_pose_;
  Rigid2 last_delta_;  // of the reported pose, for scans without odometry
  Rigid2 last_reported_pose_;
  std::vector<Hypothesis> hypotheses_;  // empty: no idea where the robot is
  int next_hypothesis_id_ = 0;
  // The last confirmed pose carried by odometry, and the distance
  // travelled since it was confirmed (no prior: unknown start).
  std::optional<Rigid2> prior_;
  double travel_since_confirmed_m_ = 0.0;
  int far_only_searches_ = 0;  // in a row, since the pose was confirmed
  int last_best_id_ = -1;
  bool localized_ = false;
  int scans_since_search_ = 0;
  int local_searches_ = 0;  // since the pose was last confirmed
};

}  // namespace seekmap::mapping

#endif  // SEEKMAP_CORE_MAPPING_LOCALIZER_H_
