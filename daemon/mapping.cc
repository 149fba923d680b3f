#include "daemon/mapping.h"

#include <variant>

#include "absl/strings/str_cat.h"
#include "seekmap/v1/mapping_state.pb.h"

namespace seekmap::daemon {
namespace {

// Messages integrated per cycle at most: bounds the cycle's work when a
// replay runs far ahead of real time.
constexpr size_t kMaxMessagesPerCycle = 2000;

}  // namespace

std::string SerializeMappingState(const MappingState& state) {
  v1::MappingState proto;
  proto.set_format_version(kMappingFormatVersion);
  proto.set_laser_scans(state.laser_scans);
  proto.set_odometry_readings(state.odometry_readings);
  proto.mutable_pose()->set_x_m(state.pose.x);
  proto.mutable_pose()->set_y_m(state.pose.y);
  proto.mutable_pose()->set_theta_rad(state.pose.theta);
  proto.mutable_trajectory()->Reserve(static_cast<int>(state.trajectory.size()));
  for (const auto& p : state.trajectory) {
    auto* out = proto.add_trajectory();
    out->set_x_m(p.x);
    out->set_y_m(p.y);
    out->set_theta_rad(p.theta);
  }
  if (state.nav) proto.set_navgraph_state(state.nav->SerializeState());
  return proto.SerializeAsString();
}

// GCC 12 reports -Wfree-nonheap-object inside absl's raw_hash_set (the
// navgraph's hash maps) when the restored builder is moved into the
// optional: a known false positive (the empty-group sentinel is never freed).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wfree-nonheap-object"
absl::StatusOr<MappingState> ParseMappingState(uint32_t format_version, const std::string& blob) {
  MappingState state;
  if (format_version == 0 && blob.empty()) return state;
  if (format_version != 1 && format_version != kMappingFormatVersion) {
    return absl::FailedPreconditionError(absl::StrCat("stored map has format version ",
                                                      format_version, "; this build reads 1..",
                                                      kMappingFormatVersion));
  }
  v1::MappingState proto;
  if (!proto.ParseFromString(blob) || proto.format_version() != format_version) {
    return absl::FailedPreconditionError("stored map is corrupt (cannot parse its state)");
  }
  state.laser_scans = proto.laser_scans();
  state.odometry_readings = proto.odometry_readings();
  state.pose = {proto.pose().x_m(), proto.pose().y_m(), proto.pose().theta_rad()};
  state.trajectory.reserve(static_cast<size_t>(proto.trajectory_size()));
  for (const auto& p : proto.trajectory()) {
    state.trajectory.push_back({p.x_m(), p.y_m(), p.theta_rad()});
  }
  if (!proto.navgraph_state().empty()) {
    auto nav =
        navgraph::NavGraphBuilder::Restore(navgraph::NavGraphOptions{}, proto.navgraph_state());
    if (!nav.ok()) {
      return absl::FailedPreconditionError(absl::StrCat(
          "stored map's navigation graph is corrupt: ", std::string(nav.status().message())));
    }
    state.nav = *std::move(nav);
  }
  return state;
}
#pragma GCC diagnostic pop

Mapping::Mapping(MessageQueue* in, MappingState initial,
                 std::unique_ptr<mapping::MapBuilder> builder, Schedule products)
    : in_(in),
      state_(std::move(initial)),
      builder_(std::move(builder)),
      products_(std::move(products)) {
  if (!state_.nav) state_.nav.emplace(navgraph::NavGraphOptions{});
  rooms_ = state_.nav->rooms();
  {
    // Until the first build: the restored graph and rooms, no grid.
    MapProductsInputs inputs;
    inputs.graph = state_.nav->graph();
    inputs.rooms = rooms_;
    products_snapshot_.Publish(
        std::make_shared<const MapProducts>(BuildMapProducts(std::move(inputs), nullptr, 0, 0)));
  }
  auto first = std::make_shared<MappingSnapshot>();
  first->laser_scans = state_.laser_scans;
  first->odometry_readings = state_.odometry_readings;
  first->pose = state_.pose;
  snapshot_.Publish(std::move(first));
  batch_.reserve(kMaxMessagesPerCycle);
}

void Mapping::Integrate(const sensors::SensorMessage& message) {
  if (const auto* scan = std::get_if<sensors::LaserScan>(&message)) {
    ++state_.laser_scans;
    last_scan_time_s_ = scan->timestamp_s;
    if (scan->has_poses) {
      ++state_.odometry_readings;
      state_.pose = scan->robot_pose;
    }
    if (builder_) {
      if (builder_->AddScan(*scan).ok()) {
        const slam::Rigid2 pose = builder_->LatestPose();
        state_.pose = {pose.x, pose.y, pose.theta};
      } else {
        ++rejected_scans_;
      }
    }
    if (state_.trajectory.size() < kMaxTrajectory) state_.trajectory.push_back(state_.pose);
    state_.nav->AddPose(scan->timestamp_s,
                        slam::Rigid2{state_.pose.x, state_.pose.y, state_.pose.theta}, scan);
  } else if (const auto* odom = std::get_if<sensors::OdometryReading>(&message)) {
    ++state_.odometry_readings;
    if (builder_) {
      builder_->AddOdometry(*odom);
    } else {
      state_.pose = odom->pose;
    }
  }
}

void Mapping::Cycle() {
  in_->PopUpTo(kMaxMessagesPerCycle, &batch_);
  for (const auto& m : batch_) Integrate(m);
  batch_.clear();
  commands_.Drain(state_, 4);
  // A command may have replaced the state (LoadMap).
  if (!state_.nav) state_.nav.emplace(navgraph::NavGraphOptions{});
  const auto now = std::chrono::steady_clock::now();
  MaybeScheduleProducts(now);
  auto snap = std::make_shared<MappingSnapshot>();
  snap->laser_scans = state_.laser_scans;
  snap->odometry_readings = state_.odometry_readings;
  snap->pose = state_.pose;
  snap->last_scan_time_s = last_scan_time_s_;
  snap->current_room = state_.nav->current_node().valid()
                           ? rooms_.RoomOfNode(state_.nav->current_node())
                           : navgraph::RoomId();
  snapshot_.Publish(std::move(snap));
}

Mapping::~Mapping() = default;

void Mapping::MaybeScheduleProducts(std::chrono::steady_clock::time_point now) {
  if (now - last_products_ < kProductsPeriod) return;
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
  inputs.laser_scans = state_.laser_scans;
  inputs.graph = state_.nav->graph();
  inputs.rooms = rooms_;
  inputs.robot_node = state_.nav->current_node();
  inputs.dropped_doors = state_.nav->false_doors_dropped();
  inputs.robot_pose = state_.pose;
  const uint64_t version = ++products_version_;
  if (!products_) {
    // No worker: graph and rooms only (no grid rendering on the loop).
    products_snapshot_.Publish(std::make_shared<const MapProducts>(
        BuildMapProducts(std::move(inputs), nullptr, kGridResolutionM, version)));
    return;
  }
  products_busy_->store(true);
  products_([this, inputs = std::move(inputs), version, busy = products_busy_]() mutable {
    products_snapshot_.Publish(std::make_shared<const MapProducts>(
        BuildMapProducts(std::move(inputs), builder_.get(), kGridResolutionM, version)));
    busy->store(false);
  });
}

}  // namespace seekmap::daemon
