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
  if (max_hypotheses < 1) return fail("max_hypotheses: must be >= 1");
  if (!(hypothesis_separation_m >= 0.0)) return fail("hypothesis_separation_m: must be >= 0");
  if (!(hypothesis_separation_rad >= 0.0)) return fail("hypothesis_separation_rad: must be >= 0");
  if (!(search_score_margin >= 0.0)) return fail("search_score_margin: must be >= 0");
  if (drop_after_bad_scans < 1) return fail("drop_after_bad_scans: must be >= 1");
  if (!(drop_score_margin > 0.0)) return fail("drop_score_margin: must be > 0");
  if (!(score_smoothing > 0.0 && score_smoothing <= 1.0)) {
    return fail("score_smoothing: must be in (0, 1]");
  }
  if (!(merge_distance_m >= 0.0)) return fail("merge_distance_m: must be >= 0");
  if (!(lost_radius_m >= 0.0)) return fail("lost_radius_m: must be >= 0");
  if (!(lost_radius_per_m >= 0.0)) return fail("lost_radius_per_m: must be >= 0");
  if (open_map_after_far_searches < 1) return fail("open_map_after_far_searches: must be >= 1");
  if (!(merge_angle_rad >= 0.0)) return fail("merge_angle_rad: must be >= 0");
  if (relocalize_every_n_scans < 1) return fail("relocalize_every_n_scans: must be >= 1");
  if (confirm_after_good_scans < 1) return fail("confirm_after_good_scans: must be >= 1");
  return true;
}

// What relocalisation tasks use: immutable after Create but for the
// result slot and the statistics.
struct Localizer::Shared {
  Shared(slam::ProbabilityGrid g, const LocalizerOptions& options)
      : grid(std::move(g)), refiner(options.refiner) {}

  // B&B search (global over the map, or local around `around`) for the
  // distinct places within the score margin of the best, each refined on
  // the denser cloud; best first.
  std::vector<slam::FastMatchResult> Search(const slam::PointCloud& search_points,
                                            const slam::PointCloud& refine_points,
                                            const std::optional<Rigid2>& around,
                                            const LocalizerOptions& options) const {
    if (search_points.empty()) return {};
    std::vector<slam::FastMatchResult> matches =
        (around.has_value() ? *local_matcher : *matcher)
            .MatchAll(around.has_value() ? *around : search_centre, search_points,
                      options.max_hypotheses, options.hypothesis_separation_m,
                      options.hypothesis_separation_rad);
    std::vector<slam::FastMatchResult> kept;
    for (slam::FastMatchResult& m : matches) {
      if (m.score < matches.front().score - options.search_score_margin) break;
      m.pose = refiner.Refine(m.pose, m.pose, refine_points, grid);
      kept.push_back(m);
    }
    return kept;
  }

  const slam::ProbabilityGrid grid;
  const slam::ScanRefiner refiner;
  std::unique_ptr<const slam::FastCorrelativeScanMatcher> matcher;        // whole map
  std::unique_ptr<const slam::FastCorrelativeScanMatcher> local_matcher;  // near a guess
  Rigid2 search_centre;

  struct Found {
    std::vector<Rigid2> poses;            // at the searched scan, best first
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
  hypotheses_.clear();
  Hypothesis h;
  h.id = next_hypothesis_id_++;
  h.pose = pose;
  h.good_scans = options_.confirm_after_good_scans - 1;
  hypotheses_.push_back(h);
  localized_ = false;
  prior_ = pose;
  travel_since_confirmed_m_ = 0.0;
  // Motion since the last scan is not known relative to the new pose.
  last_odometry_pose_.reset();
  last_delta_ = Rigid2();
  absl::MutexLock lock(&shared_->mu);
  shared_->found.reset();
}

std::vector<slam::FastMatchResult> Localizer::RelocalizeAll(const sensors::LaserScan& scan) const {
  const slam::RangeData range_data = slam::ToRangeData(scan, options_.range_data);
  return shared_->Search(
      slam::AdaptiveVoxelFilter(range_data.returns, options_.relocalization_voxel_filter),
      slam::AdaptiveVoxelFilter(range_data.returns, options_.range_data.adaptive_voxel_filter),
      std::nullopt, options_);
}

std::optional<slam::FastMatchResult> Localizer::Relocalize(const sensors::LaserScan& scan) const {
  std::vector<slam::FastMatchResult> all = RelocalizeAll(scan);
  if (all.empty()) return std::nullopt;
  return all.front();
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
  // Lost while tracking: search near the last hypothesis first, the whole
  // map after that.
  std::optional<Rigid2> around;
  if (hypothesis.has_value() && local_searches_ < options_.local_searches_before_global) {
    around = hypothesis;
    ++local_searches_;
  }
  auto task =
      [shared = shared_, odometry_pose, around, options = options_,
       search = slam::AdaptiveVoxelFilter(range_data.returns, options_.relocalization_voxel_filter),
       refine = points] {
        const auto start = std::chrono::steady_clock::now();
        const std::vector<slam::FastMatchResult> matches =
            shared->Search(search, refine, around, options);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        absl::MutexLock lock(&shared->mu);
        shared->busy = false;
        ++shared->stats.relocalization_searches;
        shared->stats.relocalization_seconds += seconds;
        if (!matches.empty()) {
          ++shared->stats.relocalizations;
          Shared::Found found;
          found.odometry_pose = odometry_pose;
          for (const slam::FastMatchResult& m : matches) found.poses.push_back(m.pose);
          shared->found = std::move(found);
        }
      };
  if (schedule_) {
    schedule_(std::move(task));
  } else {
    task();
  }
}

bool Localizer::Track(const slam::PointCloud& points, Hypothesis* h, double* score,
                      double* known_fraction) {
  const slam::ScanMatchResult match = tracking_matcher_.Match(h->pose, points, shared_->grid);
  const Rigid2 refined = refiner_.Refine(h->pose, match.pose, points, shared_->grid);
  const KnownScore known = ScoreOnKnownCells(refined, points, shared_->grid);
  *score = known.mean_probability;
  *known_fraction = known.fraction;
  // Mostly unmapped view: odometry until the map is in sight again.
  if (known.fraction < options_.min_known_fraction) return false;
  // A bad match (a changed scene, a wrong pose) still leaves the refined
  // pose as the best guess near the prediction.
  h->pose = refined;
  h->smoothed_score = h->tracked_scans == 0
                          ? known.mean_probability
                          : h->smoothed_score + options_.score_smoothing *
                                                    (known.mean_probability - h->smoothed_score);
  ++h->tracked_scans;
  if (known.mean_probability >= options_.min_tracking_score) {
    ++h->good_scans;
    h->bad_scans = 0;
  } else {
    h->good_scans = 0;
    ++h->bad_scans;
  }
  return true;
}

void Localizer::AddHypothesis(const Rigid2& pose) {
  for (const Hypothesis& h : hypotheses_) {
    if (std::hypot(h.pose.x - pose.x, h.pose.y - pose.y) <= options_.merge_distance_m &&
        std::abs(NormalizeAngle(h.pose.theta - pose.theta)) <= options_.merge_angle_rad) {
      return;  // already tracked
    }
  }
  if (static_cast<int>(hypotheses_.size()) >= options_.max_hypotheses) return;
  Hypothesis h;
  h.id = next_hypothesis_id_++;
  h.pose = pose;
  hypotheses_.push_back(h);
}

int Localizer::BestHypothesis() const {
  int best = -1;
  for (int i = 0; i < static_cast<int>(hypotheses_.size()); ++i) {
    const Hypothesis& h = hypotheses_[i];
    if (best < 0) {
      best = i;
      continue;
    }
    const Hypothesis& b = hypotheses_[best];
    // Tracked ones before untracked ones, then by smoothed score.
    if ((h.tracked_scans > 0) != (b.tracked_scans > 0)) {
      if (h.tracked_scans > 0) best = i;
    } else if (h.smoothed_score > b.smoothed_score) {
      best = i;
    }
  }
  return best;
}

void Localizer::PruneHypotheses() {
  // Converged hypotheses: keep the better.
  for (size_t i = 0; i < hypotheses_.size(); ++i) {
    for (size_t j = i + 1; j < hypotheses_.size();) {
      const Hypothesis& a = hypotheses_[i];
      const Hypothesis& b = hypotheses_[j];
      if (std::hypot(a.pose.x - b.pose.x, a.pose.y - b.pose.y) <= options_.merge_distance_m &&
          std::abs(NormalizeAngle(a.pose.theta - b.pose.theta)) <= options_.merge_angle_rad) {
        if (b.smoothed_score > a.smoothed_score) hypotheses_[i] = b;
        hypotheses_.erase(hypotheses_.begin() + j);
      } else {
        ++j;
      }
    }
  }
  if (hypotheses_.size() <= 1) return;
  const Hypothesis best = hypotheses_[BestHypothesis()];
  std::vector<Hypothesis> kept;
  for (const Hypothesis& h : hypotheses_) {
    const bool bad = h.bad_scans >= options_.drop_after_bad_scans;
    const bool behind = h.tracked_scans >= 2 && best.tracked_scans >= 2 &&
                        h.smoothed_score < best.smoothed_score - options_.drop_score_margin;
    if (!bad && !behind) kept.push_back(h);
  }
  if (kept.empty()) kept.push_back(best);
  hypotheses_ = std::move(kept);
}

absl::StatusOr<LocalizationResult> Localizer::AddScan(const sensors::LaserScan& scan) {
  if (!std::isfinite(scan.timestamp_s) || !std::isfinite(scan.angle_min_rad) ||
      !std::isfinite(scan.angle_increment_rad)) {
    return absl::InvalidArgumentError(
        absl::StrCat("scan ", scan.timestamp_text, ": non-finite timestamp or angles"));
  }
  const std::optional<Rigid2> odometry_pose = odometry_.PoseAt(scan);
  // Predict every hypothesis by the motion since the last scan.
  Rigid2 motion = last_delta_;
  if (odometry_pose.has_value() && last_odometry_pose_.has_value()) {
    motion = Between(*last_odometry_pose_, *odometry_pose);
  }
  if (num_scans_ > 0) {
    for (Hypothesis& h : hypotheses_) h.pose = h.pose * motion;
    if (prior_.has_value()) *prior_ = *prior_ * motion;
    travel_since_confirmed_m_ += std::hypot(motion.x, motion.y);
  }
  std::optional<Shared::Found> found;
  {
    absl::MutexLock lock(&shared_->mu);
    found.swap(shared_->found);
  }
  // A search that finishes after the pose was confirmed changes nothing.
  if (found.has_value() && !localized_) {
    bool near = false;
    for (const Rigid2& pose : found->poses) {
      // Carried forward by the odometry since the searched scan.
      Rigid2 carried = pose;
      if (found->odometry_pose.has_value() && odometry_pose.has_value()) {
        carried = pose * Between(*found->odometry_pose, *odometry_pose);
      }
      if (prior_.has_value() &&
          std::hypot(carried.x - prior_->x, carried.y - prior_->y) >
              options_.lost_radius_m + options_.lost_radius_per_m * travel_since_confirmed_m_) {
        continue;  // farther than the robot can have gone
      }
      near = true;
      AddHypothesis(carried);
    }
    // Found again and again only far away: the robot was carried off
    // (kidnapped), the whole map is open.
    if (near) {
      far_only_searches_ = 0;
    } else if (!found->poses.empty() &&
               ++far_only_searches_ >= options_.open_map_after_far_searches) {
      prior_.reset();
      far_only_searches_ = 0;
    }
  }

  LocalizationResult result;
  const slam::RangeData range_data = slam::ToRangeData(scan, options_.range_data);
  const slam::PointCloud points =
      slam::AdaptiveVoxelFilter(range_data.returns, options_.range_data.adaptive_voxel_filter);
  bool unmapped = false;
  if (!points.empty()) {
    for (Hypothesis& h : hypotheses_) {
      double score = 0.0, fraction = 0.0;
      Track(points, &h, &score, &fraction);
    }
    PruneHypotheses();
  }
  const int best = BestHypothesis();
  if (best >= 0) {
    Hypothesis& h = hypotheses_[best];
    const KnownScore known = ScoreOnKnownCells(h.pose, points, shared_->grid);
    result.score = known.mean_probability;
    result.known_fraction = known.fraction;
    unmapped = !points.empty() && known.fraction < options_.min_known_fraction;
    if (localized_ && h.bad_scans >= options_.lost_after_bad_scans) {
      localized_ = false;
      absl::MutexLock lock(&shared_->mu);
      ++shared_->stats.times_lost;
    } else if (hypotheses_.size() > 1) {
      localized_ = false;
    } else if (h.good_scans >= options_.confirm_after_good_scans) {
      localized_ = true;
      local_searches_ = 0;
    }
    if (localized_) {
      prior_ = h.pose;
      travel_since_confirmed_m_ = 0.0;
      far_only_searches_ = 0;
    }
  }
  // Searched while no hypothesis tracks well: look-alike places that all
  // match are told apart by motion, not by searching them again.
  bool tracking_well = false;
  for (const Hypothesis& h : hypotheses_) {
    tracking_well = tracking_well || (h.tracked_scans > 0 && h.bad_scans == 0);
  }
  if (!localized_ && !tracking_well) {
    MaybeScheduleRelocalization(
        range_data, points, odometry_pose,
        best >= 0 ? std::optional<Rigid2>(hypotheses_[best].pose) : std::nullopt);
  }

  const Rigid2 pose = best >= 0 ? hypotheses_[best].pose : last_reported_pose_ * motion;
  const int best_id = best >= 0 ? hypotheses_[best].id : -1;
  // The reported pose's motion, unless it jumped to another hypothesis.
  last_delta_ =
      num_scans_ > 0 && best_id == last_best_id_ ? Between(last_reported_pose_, pose) : Rigid2();
  last_best_id_ = best_id;
  last_reported_pose_ = pose;
  last_time_s_ = std::max(last_time_s_, scan.timestamp_s);
  if (odometry_pose.has_value()) last_odometry_pose_ = odometry_pose;
  ++num_scans_;
  result.pose = pose;
  result.localized = localized_;
  result.hypotheses = static_cast<int>(hypotheses_.size());
  {
    absl::MutexLock lock(&shared_->mu);
    ++shared_->stats.scans;
    if (localized_) ++shared_->stats.tracked_scans;
    if (unmapped) ++shared_->stats.unmapped_scans;
    if (hypotheses_.size() > 1) ++shared_->stats.ambiguous_scans;
  }
  return result;
}

LocalizerStats Localizer::Stats() const {
  absl::MutexLock lock(&shared_->mu);
  return shared_->stats;
}

}  // namespace seekmap::mapping
