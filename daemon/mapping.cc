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
  return proto.SerializeAsString();
}

absl::StatusOr<MappingState> ParseMappingState(uint32_t format_version, const std::string& blob) {
  MappingState state;
  if (format_version == 0 && blob.empty()) return state;
  if (format_version != kMappingFormatVersion) {
    return absl::FailedPreconditionError(absl::StrCat("stored map has format version ",
                                                      format_version, "; this build reads ",
                                                      kMappingFormatVersion));
  }
  v1::MappingState proto;
  if (!proto.ParseFromString(blob) || proto.format_version() != kMappingFormatVersion) {
    return absl::FailedPreconditionError("stored map is corrupt (cannot parse its state)");
  }
  state.laser_scans = proto.laser_scans();
  state.odometry_readings = proto.odometry_readings();
  state.pose = {proto.pose().x_m(), proto.pose().y_m(), proto.pose().theta_rad()};
  state.trajectory.reserve(static_cast<size_t>(proto.trajectory_size()));
  for (const auto& p : proto.trajectory()) {
    state.trajectory.push_back({p.x_m(), p.y_m(), p.theta_rad()});
  }
  return state;
}

Mapping::Mapping(MessageQueue* in, MappingState initial,
                 std::unique_ptr<mapping::MapBuilder> builder)
    : in_(in), state_(std::move(initial)), builder_(std::move(builder)) {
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
  auto snap = std::make_shared<MappingSnapshot>();
  snap->laser_scans = state_.laser_scans;
  snap->odometry_readings = state_.odometry_readings;
  snap->pose = state_.pose;
  snap->last_scan_time_s = last_scan_time_s_;
  snapshot_.Publish(std::move(snap));
}

}  // namespace seekmap::daemon
