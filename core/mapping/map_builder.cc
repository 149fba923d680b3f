#include "core/mapping/map_builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "Eigen/Eigenvalues"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace seekmap::mapping {
namespace {

Eigen::Matrix3d Information(double translation_weight, double rotation_weight) {
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  info(0, 0) = info(1, 1) = translation_weight * translation_weight;
  info(2, 2) = rotation_weight * rotation_weight;
  return info;
}

// The local -> map correction of `node` from an optimisation's corrections
// (null or empty: none yet). Nodes newer than the optimisation take its
// newest correction, as the worker carries it over to them.
// A closure the optimisation satisfies to within these joins its submaps
// in the travel graph (drift between them is then spent).
constexpr double kSatisfiedTranslationM = 0.2;
constexpr double kSatisfiedRotationRad = 2.0 * M_PI / 180.0;

Rigid2 NodeCorrection(const std::vector<Rigid2>* corrections, int node) {
  if (node < 0 || corrections == nullptr || corrections->empty()) return Rigid2();
  return (*corrections)[std::min<size_t>(static_cast<size_t>(node), corrections->size() - 1)];
}

}  // namespace

bool MapBuilderOptions::IsValid(std::string* error) const {
  if (!local.IsValid(error)) {
    *error = absl::StrCat("local.", *error);
    return false;
  }
  if (!loop_closure_matcher.IsValid(error)) {
    *error = absl::StrCat("loop_closure_matcher.", *error);
    return false;
  }
  if (!loop_closure_voxel_filter.IsValid(error)) {
    *error = absl::StrCat("loop_closure_voxel_filter.", *error);
    return false;
  }
  if (!line_extractor.IsValid(error)) {
    *error = absl::StrCat("line_extractor.", *error);
    return false;
  }
  if (!consistency.IsValid(error)) {
    *error = absl::StrCat("consistency.", *error);
    return false;
  }
  if (!verification.IsValid(error)) {
    *error = absl::StrCat("verification.", *error);
    return false;
  }
  if (!loop_closure_refiner.IsValid(error)) {
    *error = absl::StrCat("loop_closure_refiner.", *error);
    return false;
  }
  if (!optimizer.IsValid(error)) {
    *error = absl::StrCat("optimizer.", *error);
    return false;
  }
  if (optimize_every_n_nodes < 0) {
    *error = "optimize_every_n_nodes: must be >= 0";
    return false;
  }
  if (!(sampling_ratio >= 0.0 && sampling_ratio <= 1.0)) {
    *error = "sampling_ratio: must be in [0, 1]";
    return false;
  }
  if (!(min_information_ratio > 0.0 && min_information_ratio <= 1.0)) {
    *error = "min_information_ratio: must be in (0, 1]";
    return false;
  }
  if (!(max_constraint_distance_m >= 0.0)) {
    *error = "max_constraint_distance_m: must be >= 0";
    return false;
  }
  for (double w : {intra_submap_translation_weight, intra_submap_rotation_weight,
                   loop_closure_translation_weight, loop_closure_rotation_weight,
                   local_pose_translation_weight, local_pose_rotation_weight, huber_scale}) {
    if (!(w > 0.0) || !std::isfinite(w)) {
      *error = "constraint weights and huber_scale: must be finite and > 0";
      return false;
    }
  }
  return true;
}

absl::StatusOr<std::unique_ptr<MapBuilder>> MapBuilder::Create(const MapBuilderOptions& options,
                                                               Schedule schedule) {
  std::string error;
  if (!options.IsValid(&error)) return absl::InvalidArgumentError(error);
  auto local = slam::LocalSlam::Create(options.local);
  if (!local.ok()) return local.status();
  return std::unique_ptr<MapBuilder>(
      new MapBuilder(options, std::move(schedule), std::move(*local)));
}

absl::StatusOr<std::unique_ptr<MapBuilder>> MapBuilder::CreateExtending(
    const MapBuilderOptions& options, Schedule schedule, const FrozenMap& map) {
  // The replay runs inline (no schedule), then the builder gets its own.
  auto created = Create(options, nullptr);
  if (!created.ok()) return created.status();
  MapBuilder& b = **created;
  for (size_t i = 0; i < map.nodes.size(); ++i) {
    const FrozenMapNode& frozen = map.nodes[i];
    const std::string text = absl::StrFormat("%.6f", frozen.timestamp_s);
    const slam::InsertionResult insertion =
        b.local_->InsertNode(frozen.timestamp_s, text, frozen.pose, frozen.range_data);
    NodeData data = b.NodeDataFor(insertion, frozen.range_data);
    data.frozen = true;
    MapNode map_node;
    map_node.timestamp_s = frozen.timestamp_s;
    map_node.local_pose = frozen.pose;
    map_node.range_data = frozen.range_data;
    if (i == 0) {
      // The map's lines, kept in the first node's frame (it never moves).
      for (const slam::LineSegment& line : map.lines) {
        map_node.lines.push_back(line.Transformed(frozen.pose.Inverse()));
      }
    }
    b.map_nodes_.push_back(std::move(map_node));
    b.last_node_ = insertion.node_id.value;
    b.AddNodeToGraph(std::move(data));
    if (insertion.finished_submap.has_value()) b.ScheduleFinished(*insertion.finished_submap);
    b.scans_.push_back({frozen.timestamp_s, text, frozen.pose, b.last_node_});
  }
  {
    absl::MutexLock lock(&b.stats_mu_);
    b.stats_.scans = static_cast<int>(map.nodes.size());
  }
  b.schedule_ = std::move(schedule);
  return created;
}

MapBuilder::NodeData MapBuilder::NodeDataFor(const slam::InsertionResult& insertion,
                                             const slam::RangeData& range_data) {
  const slam::Node& node = local_->node(insertion.node_id);
  NodeData data;
  data.id = insertion.node_id;
  data.local_pose = node.local_pose;
  if (last_node_pose_.has_value()) {
    travel_m_ += (node.local_pose.translation() - last_node_pose_->translation()).norm();
  }
  last_node_pose_ = node.local_pose;
  data.travel_m = travel_m_;
  data.points = node.matching_points;
  data.search_points =
      slam::AdaptiveVoxelFilter(range_data.returns, options_.loop_closure_voxel_filter);
  data.submaps = insertion.insertion_submaps;
  for (slam::SubmapId id : insertion.insertion_submaps) {
    data.submap_local_poses.push_back(local_->submaps().submap(id).local_pose());
  }
  return data;
}

void MapBuilder::StartAt(const Rigid2& pose) {
  for (slam::SubmapId id : local_->Restart(pose)) ScheduleFinished(id);
  // The jump to `pose` is not travel.
  last_node_pose_.reset();
  attach_next_ = !map_nodes_.empty();
}

void MapBuilder::ScheduleFinished(slam::SubmapId id) {
  // A finished submap's grid never changes again, and Submaps keeps it at a
  // stable address: the worker may read it through this pointer.
  const slam::Submap* finished = &local_->submaps().submap(id);
  RunOrSchedule([this, id = id.value, finished] { OnSubmapFinished(id, finished); });
}

MapBuilder::MapBuilder(const MapBuilderOptions& options, Schedule schedule,
                       std::unique_ptr<slam::LocalSlam> local)
    : options_(options),
      schedule_(std::move(schedule)),
      local_(std::move(local)),
      loop_refiner_(options.loop_closure_refiner),
      optimizer_(options.optimizer) {}

MapBuilder::~MapBuilder() = default;

void MapBuilder::RunOrSchedule(std::function<void()> task) {
  if (schedule_) {
    schedule_(std::move(task));
  } else {
    task();
  }
}

void MapBuilder::AddOdometry(const sensors::OdometryReading& odometry) {
  local_->AddOdometry(odometry);
}

absl::Status MapBuilder::AddScan(const sensors::LaserScan& scan) {
  auto result = local_->AddScan(scan);
  if (!result.ok()) return result.status();
  if (result->insertion.has_value()) {
    const slam::InsertionResult& insertion = *result->insertion;
    const slam::Node& node = local_->node(insertion.node_id);
    NodeData data = NodeDataFor(insertion, result->range_data);
    MapNode map_node;
    map_node.timestamp_s = node.timestamp_s;
    map_node.local_pose = node.local_pose;
    map_node.range_data = std::move(result->range_data);
    if (options_.extract_lines) {
      const Rigid2 laser_to_tracking = slam::SensorToTracking(scan);
      for (const slam::LineSegment& line : slam::ExtractLines(scan, options_.line_extractor)) {
        map_node.lines.push_back(line.Transformed(laser_to_tracking));
      }
    }
    map_nodes_.push_back(std::move(map_node));
    last_node_ = insertion.node_id.value;
    data.attach = attach_next_;
    attach_next_ = false;
    RunOrSchedule([this, data = std::move(data)]() mutable { AddNodeToGraph(std::move(data)); });
    if (insertion.finished_submap.has_value()) ScheduleFinished(*insertion.finished_submap);
  }
  scans_.push_back({result->timestamp_s, result->timestamp_text, result->local_pose, last_node_});
  absl::MutexLock lock(&stats_mu_);
  ++stats_.scans;
  return absl::OkStatus();
}

void MapBuilder::Finish() {
  RunOrSchedule([this] { Optimize(); });
}

Rigid2 MapBuilder::GlobalPose(pose_graph::NodeId id) const { return optimizer_.pose(id); }

bool MapBuilder::Sample() {
  // xorshift64*: deterministic, so runs reproduce.
  sample_state_ ^= sample_state_ >> 12;
  sample_state_ ^= sample_state_ << 25;
  sample_state_ ^= sample_state_ >> 27;
  if (sample_state_ == 0) sample_state_ = 0x9E3779B97F4A7C15ULL;
  const uint64_t r = sample_state_ * 0x2545F4914F6CDD1DULL;
  return static_cast<double>(r >> 11) * 0x1.0p-53 < options_.sampling_ratio;
}

void MapBuilder::AddNodeToGraph(NodeData data) {
  // Local -> global correction of the newest node carries over to this one.
  Rigid2 correction;
  if (!nodes_.empty()) {
    const GlobalNode& last = nodes_.back();
    correction = GlobalPose(last.graph_id) * last.local_pose.Inverse();
  }
  GlobalNode node;
  node.local_pose = data.local_pose;
  node.travel_m = data.travel_m;
  node.points = std::move(data.points);
  node.search_points = std::move(data.search_points);
  node.frozen = data.frozen;
  node.graph_id =
      optimizer_.AddNode(correction * data.local_pose, pose_graph::NodeKind::kTrajectory);
  if (nodes_.empty() || data.frozen) optimizer_.SetFixed(node.graph_id, true);

  for (size_t i = 0; i < data.submaps.size(); ++i) {
    const int s = data.submaps[i].value;
    auto it = submaps_.find(s);
    if (it == submaps_.end()) {
      GlobalSubmap submap;
      submap.local_pose = data.submap_local_poses[i];
      submap.frozen = data.frozen;
      travel_graph_.AddSubmap(s, data.travel_m);
      submap.graph_id =
          optimizer_.AddNode(correction * submap.local_pose, pose_graph::NodeKind::kSubmap);
      it = submaps_.emplace(s, std::move(submap)).first;
    }
    pose_graph::Constraint c;
    c.from = it->second.graph_id;
    c.to = node.graph_id;
    c.measurement = Between(it->second.local_pose, node.local_pose);
    c.information = Information(options_.intra_submap_translation_weight,
                                options_.intra_submap_rotation_weight);
    optimizer_.AddConstraint(c);
    node.submaps.push_back(s);
  }
  if (!nodes_.empty()) {
    const GlobalNode& prev = nodes_.back();
    pose_graph::Constraint c;
    c.from = prev.graph_id;
    c.to = node.graph_id;
    c.measurement = Between(prev.local_pose, node.local_pose);
    c.information = data.attach ? Information(options_.loop_closure_translation_weight,
                                              options_.loop_closure_rotation_weight)
                                : Information(options_.local_pose_translation_weight,
                                              options_.local_pose_rotation_weight);
    optimizer_.AddConstraint(c);
  }
  nodes_.push_back(std::move(node));
  const int index = static_cast<int>(nodes_.size()) - 1;
  {
    absl::MutexLock lock(&stats_mu_);
    ++stats_.nodes;
    stats_.submaps = static_cast<int>(submaps_.size());
  }
  // A stored map's nodes were matched when it was built.
  if (data.frozen) return;
  // Search this node against the finished submaps it is not part of.
  for (auto& [id, submap] : submaps_) {
    if (submap.submap == nullptr) continue;
    bool own = false;
    for (int s : nodes_[index].submaps) own = own || s == id;
    if (!own && Sample()) TryLoopClosure(index, id);
  }
  if (options_.optimize_every_n_nodes > 0 &&
      ++nodes_since_optimization_ >= options_.optimize_every_n_nodes) {
    Optimize();
  }
}

void MapBuilder::OnSubmapFinished(int id, const slam::Submap* finished) {
  GlobalSubmap& submap = submaps_.at(id);
  submap.submap = finished;
  {
    absl::MutexLock lock(&stats_mu_);
    ++stats_.finished_submaps;
    stats_.finished_submap_bytes += finished->grid().MemoryBytes();
  }
  for (int n = 0; n < static_cast<int>(nodes_.size()); ++n) {
    if (submap.frozen && nodes_[n].frozen) continue;
    bool own = false;
    for (int s : nodes_[n].submaps) own = own || s == id;
    if (!own && Sample()) TryLoopClosure(n, id);
  }
}

const slam::FastCorrelativeScanMatcher& MapBuilder::MatcherFor(int s) {
  GlobalSubmap& submap = submaps_.at(s);
  if (submap.matcher != nullptr) {
    matcher_lru_.splice(matcher_lru_.begin(), matcher_lru_, submap.lru_position);
    return *submap.matcher;
  }
  submap.matcher = std::make_unique<slam::FastCorrelativeScanMatcher>(
      submap.submap->grid(), options_.loop_closure_matcher);
  matcher_bytes_ += submap.matcher->MemoryBytes();
  matcher_lru_.push_front(s);
  submap.lru_position = matcher_lru_.begin();
  // Evict the least recently used, never the one just built.
  while (matcher_bytes_ > options_.max_matcher_cache_bytes && matcher_lru_.size() > 1) {
    GlobalSubmap& old = submaps_.at(matcher_lru_.back());
    matcher_bytes_ -= old.matcher->MemoryBytes();
    old.matcher.reset();
    matcher_lru_.pop_back();
  }
  {
    absl::MutexLock lock(&stats_mu_);
    ++stats_.matcher_builds;
    stats_.matcher_cache_bytes = matcher_bytes_;
  }
  return *submap.matcher;
}

void MapBuilder::TryLoopClosure(int n, int s) {
  const GlobalNode& node = nodes_[n];
  const GlobalSubmap& submap = submaps_.at(s);
  const Rigid2 node_global = GlobalPose(node.graph_id);
  const Rigid2 submap_global = GlobalPose(submap.graph_id);
  if ((node_global.translation() - submap_global.translation()).norm() >
      options_.max_constraint_distance_m) {
    return;
  }
  {
    absl::MutexLock lock(&stats_mu_);
    ++stats_.loop_closure_searches;
  }
  // The node's pose in the submap's grid (local) frame under the current
  // estimate: L_s * inv(G_s) * G_n.
  const Rigid2 initial = submap.local_pose * Between(submap_global, node_global);
  const auto t0 = std::chrono::steady_clock::now();
  auto match = MatcherFor(s).Match(initial, node.search_points);
  {
    absl::MutexLock lock(&stats_mu_);
    stats_.loop_closure_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  if (!match.has_value()) return;
  slam::ScanRefinerSummary refine_summary;
  const Rigid2 refined = loop_refiner_.Refine(match->pose, match->pose, node.points,
                                              submap.submap->grid(), &refine_summary);

  LoopClosureRecord record;
  record.node = n;
  record.submap = s;
  record.score = match->score;
  record.innovation = Between(initial, refined);
  record.travel_m = travel_graph_.Distance(node.travel_m, node.submaps, s);
  const LoopClosureVerificationOptions& verification = options_.verification;
  if (verification.enabled) {
    if (!WithinDriftGate(record.innovation, record.travel_m, verification)) {
      record.outcome = LoopClosureRecord::Outcome::kRejectedDrift;
    } else if (!IsImmediate(record.innovation, verification) && !Corroborated(n, s, refined)) {
      record.outcome = LoopClosureRecord::Outcome::kRejectedUncorroborated;
    }
    if (record.outcome != LoopClosureRecord::Outcome::kAccepted) {
      absl::MutexLock lock(&stats_mu_);
      ++(record.outcome == LoopClosureRecord::Outcome::kRejectedDrift
             ? stats_.loop_closures_rejected_drift
             : stats_.loop_closures_rejected_uncorroborated);
      records_.push_back(record);
      return;
    }
  }

  pose_graph::Constraint c;
  c.from = submap.graph_id;
  c.to = node.graph_id;
  c.measurement = Between(submap.local_pose, refined);
  c.information =
      Information(options_.loop_closure_translation_weight, options_.loop_closure_rotation_weight);
  if (options_.loop_closure_information_from_hessian) {
    // The submap frame has the grid frame's axes (zero rotation), so the
    // Hessian's translational block is already in the constraint's frame.
    const Eigen::Matrix2d h = refine_summary.occupied_space_hessian.topLeftCorner<2, 2>();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(h);
    const double largest = eigen.eigenvalues()(1);
    if (!(largest > 0.0) || !std::isfinite(largest)) return;
    const Eigen::Vector2d ratios =
        (eigen.eigenvalues() / largest).cwiseMax(options_.min_information_ratio).cwiseMin(1.0);
    const double w2 =
        options_.loop_closure_translation_weight * options_.loop_closure_translation_weight;
    c.information.topLeftCorner<2, 2>() =
        w2 * eigen.eigenvectors() * ratios.asDiagonal() * eigen.eigenvectors().transpose();
    c.information = 0.5 * (c.information + c.information.transpose()).eval();
  }
  c.loss = {pose_graph::LossType::kHuber, options_.huber_scale};
  absl::MutexLock lock(&stats_mu_);
  loop_closures_.push_back({optimizer_.AddConstraint(c), n, s, true, records_.size()});
  records_.push_back(record);
  ++stats_.loop_closures;
}

MapBuilder::PoseGraphExport MapBuilder::ExportPoseGraph() const {
  PoseGraphExport out;
  const int n = optimizer_.num_nodes();
  out.local_poses.resize(n);
  out.optimized_poses.resize(n);
  for (const GlobalNode& node : nodes_) out.local_poses[node.graph_id.value] = node.local_pose;
  for (const auto& [id, submap] : submaps_) {
    out.local_poses[submap.graph_id.value] = submap.local_pose;
  }
  for (int i = 0; i < n; ++i) {
    const pose_graph::NodeId id{i};
    out.optimized_poses[i] = optimizer_.pose(id);
    if (optimizer_.IsFixed(id)) out.fixed_nodes.push_back(i);
  }
  for (int c = 0; c < optimizer_.num_constraints(); ++c) {
    const pose_graph::ConstraintId id{c};
    if (optimizer_.IsEnabled(id)) out.constraints.push_back(optimizer_.constraint(id));
  }
  return out;
}

std::vector<LoopClosureRecord> MapBuilder::LoopClosureRecords() const {
  absl::MutexLock lock(&stats_mu_);
  return records_;
}

bool MapBuilder::InSubmap(int n, int s) const {
  const std::vector<int>& own = nodes_[n].submaps;
  return std::find(own.begin(), own.end(), s) != own.end();
}

bool MapBuilder::Corroborated(int n, int s, const Rigid2& refined) const {
  const LoopClosureVerificationOptions& v = options_.verification;
  const slam::ProbabilityGrid& grid = submaps_.at(s).submap->grid();
  const int num_nodes = static_cast<int>(nodes_.size());
  int checked = 0, agreeing = 0;
  for (int k = 1; checked < v.corroboration_neighbours; ++k) {
    const int before = n - k * v.neighbour_step_nodes, after = n + k * v.neighbour_step_nodes;
    if (before < 0 && after >= num_nodes) break;
    for (int m : {before, after}) {
      if (m < 0 || m >= num_nodes || checked >= v.corroboration_neighbours) continue;
      if (InSubmap(m, s)) continue;
      ++checked;
      const GlobalNode& neighbour = nodes_[m];
      const Rigid2 predicted = refined * Between(nodes_[n].local_pose, neighbour.local_pose);
      const Rigid2 pose = loop_refiner_.Refine(predicted, predicted, neighbour.points, grid);
      const Rigid2 moved = Between(predicted, pose);
      if (std::hypot(moved.x, moved.y) > v.agreement_translation_m ||
          std::abs(NormalizeAngle(moved.theta)) > v.agreement_rotation_rad) {
        continue;
      }
      double sum = 0.0;
      for (const Eigen::Vector2f& p : neighbour.points) {
        sum += grid.GetProbability(grid.CellIndex(pose * p));
      }
      const double score = neighbour.points.empty() ? 0.0 : sum / neighbour.points.size();
      if (score >= options_.loop_closure_matcher.min_score) ++agreeing;
    }
  }
  return agreeing >= v.min_agreeing_neighbours;
}

bool MapBuilder::DropInconsistentClosures() {
  const LoopClosureVerificationOptions& v = options_.verification;
  const double w = options_.loop_closure_translation_weight;
  int dropped = 0;
  for (LoopClosure& closure : loop_closures_) {
    if (!closure.active) continue;
    const Eigen::Vector3d e = optimizer_.Residual(closure.constraint);
    const Eigen::Matrix2d info =
        optimizer_.constraint(closure.constraint).information.topLeftCorner<2, 2>();
    // The translational error as the best-constrained direction sees it.
    const double translation_m = std::sqrt(std::max(0.0, e.head<2>().dot(info * e.head<2>()))) / w;
    if (translation_m > v.max_residual_translation_m ||
        std::abs(e.z()) > v.max_residual_rotation_rad) {
      optimizer_.SetEnabled(closure.constraint, false);
      closure.active = false;
      ++dropped;
      absl::MutexLock lock(&stats_mu_);
      records_[closure.record].outcome = LoopClosureRecord::Outcome::kDropped;
    }
  }
  if (dropped == 0) return false;
  absl::MutexLock lock(&stats_mu_);
  stats_.loop_closures_dropped += dropped;
  return true;
}

void MapBuilder::RebuildTravelGraphJoins() {
  TravelGraph graph;
  for (int s = 0; s < travel_graph_.num_submaps(); ++s) {
    graph.AddSubmap(s, travel_graph_.first_travel_m(s));
  }
  for (const LoopClosure& closure : loop_closures_) {
    if (!closure.active) continue;
    const Eigen::Vector3d e = optimizer_.Residual(closure.constraint);
    if (e.head<2>().norm() > kSatisfiedTranslationM || std::abs(e.z()) > kSatisfiedRotationRad) {
      continue;
    }
    for (int own : nodes_[closure.node].submaps) graph.Join(own, closure.submap);
  }
  travel_graph_ = std::move(graph);
}

void MapBuilder::Optimize() {
  nodes_since_optimization_ = 0;
  if (nodes_.empty()) return;
  pose_graph::SolveSummary summary = optimizer_.Solve();
  if (options_.verification.enabled && DropInconsistentClosures()) {
    const double first_seconds = summary.solve_time_seconds;
    summary = optimizer_.Solve();
    summary.solve_time_seconds += first_seconds;
  }
  RebuildTravelGraphJoins();

  std::vector<Rigid2> corrections;
  corrections.reserve(nodes_.size());
  for (const GlobalNode& node : nodes_) {
    corrections.push_back(GlobalPose(node.graph_id) * node.local_pose.Inverse());
  }
  // Published whole: readers holding the previous vector keep it.
  corrections_.store(std::make_shared<const std::vector<Rigid2>>(std::move(corrections)));
  absl::MutexLock lock(&stats_mu_);
  ++stats_.optimizations;
  stats_.optimization_seconds += summary.solve_time_seconds;
}

Rigid2 MapBuilderView::CorrectionOfNode(int node) const {
  return NodeCorrection(corrections_.get(), node);
}

std::vector<TrajectoryPose> MapBuilderView::Trajectory() const {
  std::vector<TrajectoryPose> out;
  out.reserve(scans_.size());
  for (const ScanRecord& scan : scans_) {
    out.push_back(
        {scan.timestamp_s, scan.timestamp_text, CorrectionOfNode(scan.node) * scan.local_pose});
  }
  return out;
}

OccupancyGrid MapBuilderView::RenderOccupancyGrid(double resolution_m) const {
  std::vector<std::pair<const slam::RangeData*, Rigid2>> input;
  input.reserve(nodes_.size());
  for (size_t n = 0; n < nodes_.size(); ++n) {
    input.emplace_back(&nodes_[n].range_data,
                       CorrectionOfNode(static_cast<int>(n)) * nodes_[n].local_pose);
  }
  return mapping::RenderOccupancyGrid(input, resolution_m, inserter_);
}

FrozenMap MapBuilderView::Freeze() const {
  FrozenMap map;
  map.lines = Lines();
  map.nodes.reserve(nodes_.size());
  for (size_t n = 0; n < nodes_.size(); ++n) {
    FrozenMapNode& node = map.nodes.emplace_back();
    node.timestamp_s = nodes_[n].timestamp_s;
    node.pose = CorrectionOfNode(static_cast<int>(n)) * nodes_[n].local_pose;
    node.range_data = nodes_[n].range_data;
  }
  return map;
}

std::vector<ConsistencyNode> MapBuilderView::ConsistencyNodes() const {
  std::vector<ConsistencyNode> out;
  out.reserve(nodes_.size());
  for (size_t n = 0; n < nodes_.size(); ++n) {
    out.push_back({nodes_[n].timestamp_s,
                   CorrectionOfNode(static_cast<int>(n)) * nodes_[n].local_pose,
                   &nodes_[n].range_data});
  }
  return out;
}

std::vector<slam::LineSegment> MapBuilderView::Lines() const {
  std::vector<slam::LineSegment> lines;
  for (size_t n = 0; n < nodes_.size(); ++n) {
    const Rigid2 pose = CorrectionOfNode(static_cast<int>(n)) * nodes_[n].local_pose;
    for (const slam::LineSegment& line : nodes_[n].lines) lines.push_back(line.Transformed(pose));
  }
  return lines;
}

MapBuilderView MapBuilder::View() const {
  MapBuilderView view;
  view.scans_ = scans_.Snapshot();
  view.nodes_ = map_nodes_.Snapshot();
  view.corrections_ = corrections_.load();
  view.inserter_ = options_.local.submaps.inserter;
  return view;
}

Rigid2 MapBuilder::LatestPose() const {
  if (scans_.empty()) return Rigid2();
  return NodeCorrection(corrections_.load().get(), scans_.back().node) * scans_.back().local_pose;
}

MapBuilderStats MapBuilder::Stats() const {
  absl::MutexLock lock(&stats_mu_);
  return stats_;
}

}  // namespace seekmap::mapping
