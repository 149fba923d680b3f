#include "core/mapping/localizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "core/mapping/map_builder.h"

namespace seekmap::mapping {
namespace {

struct KnownScore {
  double mean_probability = 0.0;  // over the points on known cells
  double fraction = 0.0;          // of the points on known cells
};

KnownScore ScoreOnKnownCells(const Rigid2& pose, const slam::PointCloud& points,
                             const slam::ProbabilityGrid& grid) {
  KnownScore score;
  int known = 0;
  double sum = 0.0;
  for (const Eigen::Vector2f& p : points) {
    const Eigen::Array2i cell = grid.CellIndex(pose * p);
    if (!grid.IsKnown(cell)) continue;
    ++known;
    sum += grid.GetProbability(cell);
  }
  if (known > 0) score.mean_probability = sum / known;
  if (!points.empty()) score.fraction = static_cast<double>(known) / points.size();
  return score;
}

}  // namespace

LocalizerOptions::LocalizerOptions() : LocalizerOptions(FromMapping(MapBuilderOptions())) {}

LocalizerOptions LocalizerOptions::FromMapping(const MapBuilderOptions& mapping) {
  // Not the default constructor (which delegates here): the aggregate's own
  // member defaults, then mapping's.
  LocalizerOptions o(Uninitialized{});
  o.range_data = mapping.local.range_data;
  o.resolution_m = mapping.local.submaps.resolution_m;
  o.inserter = mapping.local.submaps.inserter;
  o.tracking_matcher = mapping.local.correlative_scan_matcher;
  o.refiner = mapping.local.scan_refiner;
  // The whole map, every heading; one level deeper than loop closure's
  // search (the window is the map, not 3 m).
  o.relocalization_matcher.branch_and_bound_depth = 8;
  o.relocalization_matcher.angular_search_window_rad = M_PI;
  o.relocalization_matcher.min_score = 0.6;
  o.relocalization_voxel_filter = mapping.loop_closure_voxel_filter;
  // Loop closure's search, wider in angle.
  o.local_relocalization_matcher = mapping.loop_closure_matcher;
  o.local_relocalization_matcher.angular_search_window_rad = 30.0 * M_PI / 180.0;
  o.local_relocalization_matcher.min_score = o.relocalization_matcher.min_score;
  return o;
}

bool LocalizerOptions::IsValid(std::string* error) const {
  std::string sub;
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!range_data.IsValid(&sub)) return fail(absl::StrCat("range_data.", sub));
  if (!(resolution_m > 0.0)) return fail("resolution_m: must be > 0");
  if (!inserter.IsValid(&sub)) return fail(absl::StrCat("inserter.", sub));
  if (!tracking_matcher.IsValid(&sub)) return fail(absl::StrCat("tracking_matcher.", sub));
  if (!refiner.IsValid(&sub)) return fail(absl::StrCat("refiner.", sub));
  if (!(min_known_fraction >= 0.0 && min_known_fraction <= 1.0)) {
    return fail("min_known_fraction: must be in [0, 1]");
  }
  if (!(min_tracking_score >= 0.0 && min_tracking_score <= 1.0)) {
    return fail("min_tracking_score: must be in [0, 1]");
  }
  if (lost_after_bad_scans < 1) return fail("lost_after_bad_scans: must be >= 1");
  if (!relocalization_matcher.IsValid(&sub)) {
    return fail(absl::StrCat("relocalization_matcher.", sub));
  }
  if (!local_relocalization_matcher.IsValid(&sub)) {
    return fail(absl::StrCat("local_relocalization_matcher.", sub));
  }
  if (local_searches_before_global < 0) return fail("local_searches_before_global: must be >= 0");
  if (!relocalization_voxel_filter.IsValid(&sub)) {
    return fail(absl::StrCat("relocalization_voxel_filter.", sub));
  }
  if (!(relocalization_margin >= 0.0)) return fail("relocalization_margin: must be >= 0");
  if (relocalize_every_n_scans < 1) return fail("relocalize_every_n_scans: must be >= 1");
  if (confirm_after_good_scans < 1) return fail("confirm_after_good_scans: must be >= 1");
  return true;
}

// What relocalisation tasks use: immutable after Create but for the
// result slot and the statistics.
struct Localizer::Shared {
  Shared(slam::ProbabilityGrid g, const LocalizerOptions& options)
      : grid(std::move(g)), refiner(options.refiner) {}

  // B&B search (global over the map, or local around `around`), then
  // refinement on the denser cloud.
  std::optional<slam::FastMatchResult> Search(const slam::PointCloud& search_points,
                                              const slam::PointCloud& refine_points,
                                              const std::optional<Rigid2>& around) const {
    if (search_points.empty()) return std::nullopt;
    std::optional<slam::FastMatchResult> match = around.has_value()
                                                     ? local_matcher->Match(*around, search_points)
                                                     : matcher->Match(search_centre, search_points);
    if (!match.has_value()) return std::nullopt;
    match->pose = refiner.Refine(match->pose, match->pose, refine_points, grid);
    return match;
  }

  const slam::ProbabilityGrid grid;
  const slam::ScanRefiner refiner;
  std::unique_ptr<const slam::FastCorrelativeScanMatcher> matcher;        // whole map
  std::unique_ptr<const slam::FastCorrelativeScanMatcher> local_matcher;  // near a guess
  Rigid2 search_centre;

  struct Found {
    Rigid2 pose;                          // at the searched scan
    std::optional<Rigid2> odometry_pose;  // odometry at that scan
  };
  mutable absl::Mutex mu;
  bool busy ABSL_GUARDED_BY(mu) = false;
  std::optional<Found> found ABSL_GUARDED_BY(mu);
  LocalizerStats stats ABSL_GUARDED_BY(mu);
};

absl::StatusOr<std::unique_ptr<Localizer>> Localizer::Create(const LocalizerOptions& options,
                                                             std::shared_ptr<const FrozenMap> map,
                                                             Schedule schedule) {
  std::string error;
  if (!options.IsValid(&error)) {
    return absl::InvalidArgumentError(absl::StrCat("LocalizerOptions: ", error));
  }
  if (map == nullptr || map->nodes.empty()) {
    return absl::InvalidArgumentError("localisation needs a map with at least one node");
  }
  std::vector<std::pair<const slam::RangeData*, Rigid2>> input;
  input.reserve(map->nodes.size());
  for (const FrozenMapNode& node : map->nodes) input.emplace_back(&node.range_data, node.pose);
  auto shared = std::make_shared<Shared>(
      RenderProbabilityGrid(input, options.resolution_m, options.inserter), options);
  // The window covers the whole grid from its centre.
  const slam::ProbabilityGrid& grid = shared->grid;
  const double half_w = 0.5 * grid.width() * grid.resolution_m();
  const double half_h = 0.5 * grid.height() * grid.resolution_m();
  shared->search_centre = Rigid2{grid.origin().x() + half_w, grid.origin().y() + half_h, 0.0};
  slam::FastCorrelativeScanMatcherOptions matcher_options = options.relocalization_matcher;
  matcher_options.linear_search_window_m = std::max(half_w, half_h) + grid.resolution_m();
  shared->matcher = std::make_unique<slam::FastCorrelativeScanMatcher>(grid, matcher_options);
  shared->local_matcher = std::make_unique<slam::FastCorrelativeScanMatcher>(
      grid, options.local_relocalization_matcher);
  return std::unique_ptr<Localizer>(
      new Localizer(options, std::move(map), std::move(schedule), std::move(shared)));
}

Localizer::Localizer(const LocalizerOptions& options, std::shared_ptr<const FrozenMap> map,
                     Schedule schedule, std::shared_ptr<Shared> shared)
    : options_(options),
      map_(std::move(map)),
      schedule_(std::move(schedule)),
      shared_(std::move(shared)),
      occupancy_(ToOccupancyGrid(shared_->grid)),
      tracking_matcher_(options.tracking_matcher),
      refiner_(options.refiner) {}

Localizer::~Localizer() = default;

void Localizer::AddOdometry(const sensors::OdometryReading& odometry) {
  odometry_.Add(odometry, last_time_s_);
}

void Localizer::SetPose(const Rigid2& pose) {
  pose_ = pose;
  have_pose_ = true;
  localized_ = false;
  bad_scans_ = 0;
  good_scans_ = options_.confirm_after_good_scans - 1;
  // Motion since the last scan is not known relative to the new pose.
  last_odometry_pose_.reset();
  last_delta_ = Rigid2();
  absl::MutexLock lock(&shared_->mu);
  shared_->found.reset();
}

std::optional<slam::FastMatchResult> Localizer::Relocalize(const sensors::LaserScan& scan) const {
  const slam::RangeData range_data = slam::ToRangeData(scan, options_.range_data);
  return shared_->Search(
      slam::AdaptiveVoxelFilter(range_data.returns, options_.relocalization_voxel_filter),
      slam::AdaptiveVoxelFilter(range_data.returns, options_.range_data.adaptive_voxel_filter),
      std::nullopt);
}

void Localizer::MaybeScheduleRelocalization(const slam::RangeData& range_data,
                                            const slam::PointCloud& points,
                                            const std::optional<Rigid2>& odometry_pose,
                                            const std::optional<Rigid2>& hypothesis) {
  if (++scans_since_search_ < options_.relocalize_every_n_scans && num_scans_ > 0) return;
  {
    absl::MutexLock lock(&shared_->mu);
    if (shared_->busy || shared_->found.has_value()) return;
    shared_->busy = true;
  }
  scans_since_search_ = 0;
  // Lost while tracking: search near the last hypothesis first (a wrong
  // far-away look-alike cannot win there), the whole map after that.
  std::optional<Rigid2> around;
  if (hypothesis.has_value() && local_searches_ < options_.local_searches_before_global) {
    around = hypothesis;
    ++local_searches_;
  }
  auto task =
      [shared = shared_, odometry_pose, hypothesis, around, margin = options_.relocalization_margin,
       search = slam::AdaptiveVoxelFilter(range_data.returns, options_.relocalization_voxel_filter),
       refine = points] {
        const auto start = std::chrono::steady_clock::now();
        std::optional<slam::FastMatchResult> match = shared->Search(search, refine, around);
        if (match.has_value() && hypothesis.has_value() && !around.has_value()) {
          const bool near =
              std::hypot(match->pose.x - hypothesis->x, match->pose.y - hypothesis->y) < 0.5 &&
              std::abs(NormalizeAngle(match->pose.theta - hypothesis->theta)) < 10.0 * M_PI / 180.0;
          if (!near &&
              ScoreOnKnownCells(match->pose, refine, shared->grid).mean_probability <
                  ScoreOnKnownCells(*hypothesis, refine, shared->grid).mean_probability + margin) {
            match.reset();  // not clearly better than staying
          }
        }
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        absl::MutexLock lock(&shared->mu);
        shared->busy = false;
        ++shared->stats.relocalization_searches;
        shared->stats.relocalization_seconds += seconds;
        if (match.has_value()) {
          ++shared->stats.relocalizations;
          shared->found = Shared::Found{match->pose, odometry_pose};
        }
      };
  if (schedule_) {
    schedule_(std::move(task));
  } else {
    task();
  }
}

absl::StatusOr<LocalizationResult> Localizer::AddScan(const sensors::LaserScan& scan) {
  if (!std::isfinite(scan.timestamp_s) || !std::isfinite(scan.angle_min_rad) ||
      !std::isfinite(scan.angle_increment_rad)) {
    return absl::InvalidArgumentError(
        absl::StrCat("scan ", scan.timestamp_text, ": non-finite timestamp or angles"));
  }
  const std::optional<Rigid2> odometry_pose = odometry_.PoseAt(scan);
  Rigid2 predicted = pose_;
  std::optional<Shared::Found> found;
  bool jumped = false;
  {
    absl::MutexLock lock(&shared_->mu);
    found.swap(shared_->found);
  }
  if (found.has_value()) {
    // Carry the searched scan's pose forward by the odometry since.
    predicted = found->pose;
    if (found->odometry_pose.has_value() && odometry_pose.has_value()) {
      predicted = found->pose * Between(*found->odometry_pose, *odometry_pose);
    }
    have_pose_ = true;
    jumped = true;
    good_scans_ = 0;
    bad_scans_ = 0;
  } else if (num_scans_ > 0) {
    if (odometry_pose.has_value() && last_odometry_pose_.has_value()) {
      predicted = pose_ * Between(*last_odometry_pose_, *odometry_pose);
    } else {
      predicted = pose_ * last_delta_;
    }
  }

  LocalizationResult result;
  Rigid2 pose = predicted;
  const slam::RangeData range_data = slam::ToRangeData(scan, options_.range_data);
  const slam::PointCloud points =
      slam::AdaptiveVoxelFilter(range_data.returns, options_.range_data.adaptive_voxel_filter);
  bool unmapped = false;
  if (have_pose_ && !points.empty()) {
    const slam::ScanMatchResult match = tracking_matcher_.Match(predicted, points, shared_->grid);
    const Rigid2 refined = refiner_.Refine(predicted, match.pose, points, shared_->grid);
    const KnownScore known = ScoreOnKnownCells(refined, points, shared_->grid);
    result.score = known.mean_probability;
    result.known_fraction = known.fraction;
    if (known.fraction < options_.min_known_fraction) {
      // Mostly unmapped view: odometry until the map is in sight again.
      unmapped = true;
    } else if (known.mean_probability >= options_.min_tracking_score) {
      pose = refined;
      bad_scans_ = 0;
      if (++good_scans_ >= options_.confirm_after_good_scans) {
        localized_ = true;
        local_searches_ = 0;
      }
    } else {
      // A bad match (a changed scene, a wrong pose): the refined pose is
      // still the best guess near the prediction.
      pose = refined;
      good_scans_ = 0;
      if (++bad_scans_ >= options_.lost_after_bad_scans && localized_) {
        localized_ = false;
        absl::MutexLock lock(&shared_->mu);
        ++shared_->stats.times_lost;
      }
    }
  }
  if (!localized_) {
    MaybeScheduleRelocalization(range_data, points, odometry_pose,
                                have_pose_ ? std::optional<Rigid2>(pose) : std::nullopt);
  }

  last_delta_ = num_scans_ > 0 && !jumped ? Between(pose_, pose) : Rigid2();
  pose_ = pose;
  last_time_s_ = std::max(last_time_s_, scan.timestamp_s);
  if (odometry_pose.has_value()) last_odometry_pose_ = odometry_pose;
  ++num_scans_;
  result.pose = pose;
  result.localized = localized_;
  {
    absl::MutexLock lock(&shared_->mu);
    ++shared_->stats.scans;
    if (localized_) ++shared_->stats.tracked_scans;
    if (unmapped) ++shared_->stats.unmapped_scans;
  }
  return result;
}

LocalizerStats Localizer::Stats() const {
  absl::MutexLock lock(&shared_->mu);
  return shared_->stats;
}

}  // namespace seekmap::mapping
