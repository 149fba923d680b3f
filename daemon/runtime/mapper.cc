#include "daemon/runtime/mapper.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <variant>

#include "absl/strings/str_cat.h"
#include "daemon/runtime/log.h"

namespace seekmap::runtime {
namespace {

// Messages integrated per cycle at most, and per look at the clock: bound
// the cycle's work when a replay runs far ahead of real time.
constexpr size_t kMaxMessagesPerCycle = 2000;
constexpr size_t kMessagesPerBatch = 4;

}  // namespace

void RaiseRoomIdsAboveLabels(const std::vector<uint64_t>& labelled_room_ids,
                             const navgraph::NavGraphOptions& nav_options, MappingState* state) {
  state->next_extra_room_id = ExtraRoomIdAboveLabels(state->next_extra_room_id, labelled_room_ids);
  if (!state->nav) state->nav.emplace(nav_options);
  state->nav->RaiseNextRoomId(GraphRoomIdAboveLabels(1, labelled_room_ids));
}

Mapper::Mapper(const MapperOptions& options, SensorQueue* in, MapSession initial, Schedule products,
               Schedule global)
    : options_(options),
      in_(in),
      state_(std::move(initial.state)),
      builder_(std::move(initial.builder)),
      products_schedule_(std::move(products)),
      global_(std::move(global)) {
  Adopt();
  PublishStatus();
  batch_.reserve(kMessagesPerBatch);
}

Mapper::~Mapper() = default;

void Mapper::Adopt() {
  if (!state_.nav) state_.nav.emplace(options_.navgraph);
  state_.generation = ++generations_;
  rooms_ = state_.nav->rooms();
  products_scans_ = UINT64_MAX;
  last_products_ = {};
  PublishInitialProducts();
}

void Mapper::PublishInitialProducts() {
  // Until the first build: the state's graph and rooms, no grid.
  MapProductsInputs inputs;
  inputs.generation = state_.generation;
  inputs.next_extra_room_id = state_.next_extra_room_id;
  inputs.stored_areas = state_.extra_room_areas;
  inputs.graph = state_.nav->graph();
  inputs.rooms = rooms_;
  auto initial = std::make_shared<const MapProducts>(
      BuildMapProducts(std::move(inputs), nullptr, ++products_version_));
  absl::MutexLock lock(&publish_mu_);
  live_generation_ = state_.generation;
  products_.Publish(std::move(initial));
}

// GCC 12 reports -Wmaybe-uninitialized inside absl's raw_hash_set (the
// navgraph's hash maps) when a MappingState is moved: a false positive.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
MapSession Mapper::Swap(MapSession next) {
  MapSession old{std::move(state_), std::move(builder_)};
  state_ = std::move(next.state);
  builder_ = std::move(next.builder);
  localized_ = false;
  localization_score_ = 0.0;
  localization_hypotheses_ = 0;
  last_scan_time_s_ = 0.0;
  last_scan_ = nullptr;
  extension_requested_ = false;
  extending_ = false;
  Adopt();
  // Before the command completes: a status call right after it sees the new
  // session, not the last cycle's.
  PublishStatus();
  return old;
}
#pragma GCC diagnostic pop

absl::StatusOr<std::shared_ptr<mapping::MapBuilder>> Mapper::CreateBuilder() const {
  if (!options_.slam_enabled) return std::shared_ptr<mapping::MapBuilder>();
  auto created = mapping::MapBuilder::Create(options_.mapping, global_);
  if (!created.ok()) return created.status();
  return std::shared_ptr<mapping::MapBuilder>(std::move(*created));
}

absl::StatusOr<MapSession> Mapper::SessionFor(MappingState state) const {
  MapSession session;
  if (state.slam_map) {
    if (!state.localizer) {
      auto localizer = CreateLocalizer(state.slam_map);
      if (!localizer.ok()) return localizer.status();
      state.localizer = *std::move(localizer);
    }
  } else {
    auto builder = CreateBuilder();
    if (!builder.ok()) return builder.status();
    session.builder = *std::move(builder);
  }
  session.state = std::move(state);
  return session;
}

absl::StatusOr<std::shared_ptr<mapping::Localizer>> Mapper::CreateLocalizer(
    std::shared_ptr<const mapping::FrozenMap> map) const {
  auto created = mapping::Localizer::Create(options_.localizer, std::move(map), global_);
  if (!created.ok()) return created.status();
  return std::shared_ptr<mapping::Localizer>(std::move(*created));
}

void Mapper::Retire(std::shared_ptr<mapping::MapBuilder> builder) const {
  // The worker is serial: the builder's queued tasks run before this.
  if (builder && global_) global_([builder = std::move(builder)]() mutable { builder.reset(); });
}

std::optional<mapping::MapBuilderView> Mapper::SlamView() const {
  if (!builder_ || state_.localizer) return std::nullopt;
  return builder_->View();
}

void Mapper::MaybeExtend() {
  if (!options_.slam_enabled || !options_.extend_loaded_maps || !state_.slam_map) return;
  if (!extension_requested_) {
    extension_requested_ = true;
    auto task = [extension = extension_, generation = state_.generation, map = state_.slam_map,
                 options = options_.mapping, global = global_] {
      auto created = mapping::MapBuilder::CreateExtending(options, global, *map);
      absl::MutexLock lock(&extension->mu);
      extension->generation = generation;
      extension->builder = nullptr;
      extension->error.clear();
      if (created.ok()) {
        extension->builder = std::move(*created);
      } else {
        extension->error = std::string(created.status().message());
      }
    };
    if (global_) {
      global_(std::move(task));
    } else {
      task();
    }
  }
  std::shared_ptr<mapping::MapBuilder> grown;
  {
    absl::MutexLock lock(&extension_->mu);
    if (extension_->generation != state_.generation) return;
    if (!extension_->error.empty()) {
      LogWarning(absl::StrCat("the loaded map cannot grow (localising only): ", extension_->error));
      extension_->error.clear();
      return;
    }
    grown = std::move(extension_->builder);
  }
  if (!grown) return;
  // The robot is where the localizer has it: the trajectory goes on there.
  grown->StartAt(Rigid2{state_.pose.x, state_.pose.y, state_.pose.theta});
  builder_ = std::move(grown);
  extending_ = true;
  // The map now lives in the builder (SaveMap freezes it from there).
  state_.localizer.reset();
  state_.slam_map.reset();
}

void Mapper::Integrate(const sensors::SensorMessage& message) {
  if (const auto* scan = std::get_if<sensors::LaserScan>(&message)) {
    ++state_.laser_scans;
    if (state_.localizer && localized_) MaybeExtend();
    last_scan_time_s_ = scan->timestamp_s;
    last_scan_ = std::make_shared<const sensors::LaserScan>(*scan);
    if (state_.localizer) {
      auto result = state_.localizer->AddScan(*scan);
      if (!result.ok()) {
        ++rejected_scans_;
        return;
      }
      localized_ = result->localized;
      localization_score_ = result->score;
      localization_hypotheses_ = result->hypotheses;
      state_.pose = {result->pose.x, result->pose.y, result->pose.theta};
      // Until the pose is found it is a guess: it goes into neither the
      // trajectory nor the graph.
      if (!localized_) return;
      if (state_.trajectory.size() < kMaxTrajectory) state_.trajectory.push_back(state_.pose);
      state_.nav->AddPose(scan->timestamp_s, result->pose, scan);
      return;
    }
    if (scan->has_poses) {
      ++state_.odometry_readings;
      state_.pose = scan->robot_pose;
    }
    if (builder_) {
      if (builder_->AddScan(*scan).ok()) {
        const Rigid2 pose = builder_->LatestPose();
        state_.pose = {pose.x, pose.y, pose.theta};
      } else {
        ++rejected_scans_;
      }
    }
    if (state_.trajectory.size() < kMaxTrajectory) state_.trajectory.push_back(state_.pose);
    state_.nav->AddPose(scan->timestamp_s, Rigid2{state_.pose.x, state_.pose.y, state_.pose.theta},
                        scan);
  } else if (const auto* odom = std::get_if<sensors::OdometryReading>(&message)) {
    ++state_.odometry_readings;
    if (state_.localizer) {
      state_.localizer->AddOdometry(*odom);
    } else if (builder_) {
      builder_->AddOdometry(*odom);
    } else {
      state_.pose = odom->pose;
    }
  }
}

void Mapper::Cycle() {
  const auto start = std::chrono::steady_clock::now();
  for (size_t integrated = 0; integrated < kMaxMessagesPerCycle;) {
    in_->PopUpTo(std::min(kMessagesPerBatch, kMaxMessagesPerCycle - integrated), &batch_);
    if (batch_.empty()) break;
    for (const auto& m : batch_) Integrate(m);
    integrated += batch_.size();
    batch_.clear();
    if (std::chrono::steady_clock::now() - start >= options_.cycle_budget) break;
  }
  commands_.Drain(*this, 4);
  MaybeScheduleProducts(std::chrono::steady_clock::now());
  PublishStatus();
}

void Mapper::PublishStatus() {
  auto status = std::make_shared<MapperStatus>();
  status->laser_scans = state_.laser_scans;
  status->odometry_readings = state_.odometry_readings;
  status->pose = state_.pose;
  status->last_scan_time_s = last_scan_time_s_;
  status->last_scan = last_scan_;
  status->mode = state_.localizer ? MappingMode::kLocalizing
                 : extending_     ? MappingMode::kExtending
                 : builder_       ? MappingMode::kMapping
                                  : MappingMode::kOdometry;
  status->localized = (state_.localizer && localized_) || extending_;
  status->localization_score = state_.localizer ? localization_score_ : 0.0;
  status->localization_hypotheses = state_.localizer ? localization_hypotheses_ : 0;
  status->rejected_scans = rejected_scans_;
  status->generation = state_.generation;
  status->current_node = state_.nav->current_node();
  status->current_room = state_.nav->current_node().valid()
                             ? rooms_.RoomOfNode(state_.nav->current_node())
                             : navgraph::RoomId();
  status->trajectory = state_.trajectory.Snapshot();
  status->slam = SlamView();
  status_.Publish(std::move(status));
}

void Mapper::MaybeScheduleProducts(std::chrono::steady_clock::time_point now) {
  if (now - last_products_ < options_.products_period) return;
  // The last build is still running: try again next cycle.
  if (products_busy_->load()) return;
  const uint64_t changes = state_.laser_scans + state_.nav->graph().nodes().size();
  if (changes == products_scans_) return;
  // The partition is cheap (graph-sized) and keeps room ids stable; it runs
  // here so that ids follow the builder's history.
  rooms_ = state_.nav->rooms();
  last_products_ = now;
  products_scans_ = changes;
  MapProductsInputs inputs;
  // The last products continue their extra-room ids if they are of this
  // map; their counter goes into the state (stored with the map).
  std::shared_ptr<const MapProducts> previous = products_.Get();
  if (previous->generation == state_.generation) {
    state_.next_extra_room_id =
        std::max(state_.next_extra_room_id, previous->areas.next_extra_room_id);
    inputs.previous = std::move(previous);
  }
  inputs.generation = state_.generation;
  inputs.next_extra_room_id = state_.next_extra_room_id;
  inputs.stored_areas = state_.extra_room_areas;
  inputs.laser_scans = state_.laser_scans;
  inputs.graph = state_.nav->graph();
  inputs.rooms = rooms_;
  inputs.robot_node = state_.nav->current_node();
  inputs.dropped_doors = state_.nav->false_doors_dropped();
  inputs.robot_pose = state_.pose;
  inputs.clearance_m = options_.navigation_clearance_m;
  const uint64_t version = ++products_version_;
  if (!products_schedule_) {
    // No worker: graph and rooms only (no grid rendering on the loop).
    products_.Publish(
        std::make_shared<const MapProducts>(BuildMapProducts(std::move(inputs), nullptr, version)));
    return;
  }
  GridSource grid;
  const mapping::MapConsistencyOptions consistency = options_.mapping.consistency;
  if (state_.localizer) {
    grid = [localizer = state_.localizer] { return localizer->occupancy_grid(); };
    if (state_.slam_map) {
      inputs.slam_nodes = state_.slam_map->nodes.size();
      inputs.consistency = [map = state_.slam_map, consistency] {
        return mapping::EvaluateConsistency(*map, consistency);
      };
    }
  } else if (builder_ && state_.laser_scans > 0) {
    const double resolution = options_.grid_resolution_m;
    auto view = std::make_shared<const mapping::MapBuilderView>(builder_->View());
    grid = [view, resolution] { return view->RenderOccupancyGrid(resolution); };
    inputs.slam_nodes = view->num_nodes();
    inputs.consistency = [view, consistency] {
      return mapping::EvaluateConsistency(view->ConsistencyNodes(), consistency);
    };
  }
  products_busy_->store(true);
  products_schedule_([this, inputs = std::move(inputs), grid = std::move(grid), version,
                      busy = products_busy_]() mutable {
    const uint64_t generation = inputs.generation;
    auto built =
        std::make_shared<const MapProducts>(BuildMapProducts(std::move(inputs), grid, version));
    {
      absl::MutexLock lock(&publish_mu_);
      if (generation == live_generation_) products_.Publish(std::move(built));
    }
    busy->store(false);
  });
}

}  // namespace seekmap::runtime
