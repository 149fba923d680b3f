#include "daemon/runtime/tasks/navigator.h"

#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "daemon/runtime/mapper.h"

namespace seekmap::runtime {

std::string_view NavigationStateName(NavigationState state) {
  switch (state) {
    case NavigationState::kIdle:
      return "idle";
    case NavigationState::kDriving:
      return "driving";
    case NavigationState::kArrived:
      return "arrived";
    case NavigationState::kFailed:
      return "failed";
    case NavigationState::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

absl::Status NavigatorOptions::Validate() const {
  if (absl::Status s = follower.Validate(); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("follower.", s.message()));
  }
  if (planner.entry_candidates < 1 || planner.entry_candidates > 1000) {
    return absl::InvalidArgumentError(absl::StrCat(
        "planner.entry_candidates: must be in [1, 1000], got ", planner.entry_candidates));
  }
  if (!std::isfinite(clearance_margin_m) || clearance_margin_m < 0.0 || clearance_margin_m > 1.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("clearance_margin_m: must be in [0, 1], got ", clearance_margin_m));
  }
  if (blocked_timeout.count() <= 0 || stall_timeout.count() <= 0) {
    return absl::InvalidArgumentError("blocked_timeout_ms, stall_timeout_ms: must be positive");
  }
  return absl::OkStatus();
}

Navigator::Navigator(const Mapper* mapper, drivers::MobileBaseInterface* base,
                     const NavigatorOptions& options, std::function<bool()> base_free)
    : mapper_(mapper), base_(base), options_(options), base_free_(std::move(base_free)) {}

absl::StatusOr<uint64_t> Navigator::StartGoal(const NavigationGoal& goal, drivers::SteadyTime now) {
  if (!std::isfinite(goal.x_m) || !std::isfinite(goal.y_m) ||
      (goal.theta_rad.has_value() && !std::isfinite(*goal.theta_rad))) {
    return absl::InvalidArgumentError("goal: x_m, y_m and theta_rad must be finite");
  }
  if (absl::Status s = CanDrive(); !s.ok()) return s;
  const std::shared_ptr<const MapperStatus> status = mapper_->status();
  const std::shared_ptr<const MapProducts> products = mapper_->products();
  if (products->clearance == nullptr || status->laser_scans == 0) {
    return absl::FailedPreconditionError("no map yet: goals need the map's occupancy grid");
  }
  const navigation::GridClearance& clearance = *products->clearance;
  absl::StatusOr<navigation::Path> path = navigation::PlanPath(
      products->graph, status->pose.x, status->pose.y, goal.x_m, goal.y_m,
      [&](double x0, double y0, double x1, double y1) {
        return clearance.SegmentFree(x0, y0, x1, y1);
      },
      options_.planner);
  if (!path.ok()) return path.status();
  current_ = NavigatorStatus();
  current_.goal_id = status_.Get()->goal_id + 1;
  current_.state = NavigationState::kDriving;
  current_.goal = goal;
  current_.path = *path;
  follower_.emplace(*std::move(path), goal.theta_rad, options_.follower);
  blocked_since_ = drivers::SteadyTime{};
  progress_at_ = now;
  best_waypoint_ = 0;
  best_distance_ = std::numeric_limits<double>::infinity();
  Publish();
  return current_.goal_id;
}

absl::Status Navigator::CanDrive() const {
  if (base_ == nullptr || !base_->limits().drivable) {
    return absl::FailedPreconditionError("the base is not drivable (a replayed log?)");
  }
  if (!base_free_()) {
    return absl::FailedPreconditionError(
        "another task drives the base (the simulator's coverage tour): wait until it is done");
  }
  return absl::OkStatus();
}

absl::Status Navigator::Cancel() {
  if (current_.state == NavigationState::kDriving) {
    Finish(NavigationState::kCancelled, "cancelled");
  }
  if (base_ != nullptr) return base_->Stop();
  return absl::OkStatus();
}

void Navigator::Finish(NavigationState state, std::string message) {
  follower_.reset();
  current_.state = state;
  current_.blocked = false;
  current_.message = std::move(message);
  if (base_ != nullptr) (void)base_->Stop();
  Publish();
}

void Navigator::Publish() { status_.Publish(std::make_shared<const NavigatorStatus>(current_)); }

void Navigator::Cycle(drivers::SteadyTime now) {
  commands_.Drain(*this, 4);
  if (base_ == nullptr || !base_->limits().drivable || !base_free_()) return;
  if (!follower_.has_value()) {
    (void)base_->Stop();  // a command every cycle (see the class comment)
    return;
  }
  const std::shared_ptr<const MapperStatus> status = mapper_->status();
  const navigation::FollowCommand c = follower_->Step(status->pose, status->last_scan.get());
  current_.waypoint = c.waypoint;
  if (c.state == navigation::FollowState::kArrived) {
    Finish(NavigationState::kArrived, "");
    return;
  }
  // Progress: a later waypoint, or closer to the current one.
  const navigation::Waypoint& target = follower_->path().waypoints[c.waypoint];
  const double distance = std::hypot(target.x_m - status->pose.x, target.y_m - status->pose.y);
  if (c.waypoint > best_waypoint_ || distance < best_distance_ - 0.05) {
    best_waypoint_ = c.waypoint;
    best_distance_ = distance;
    progress_at_ = now;
  }
  const bool blocked = c.state == navigation::FollowState::kBlocked;
  if (blocked && !current_.blocked) blocked_since_ = now;
  current_.blocked = blocked;
  current_.message =
      blocked ? absl::StrFormat("an obstacle %.2f m ahead", c.obstacle_m) : std::string();
  if (blocked && now - blocked_since_ >= options_.blocked_timeout) {
    Finish(NavigationState::kFailed,
           absl::StrFormat("blocked by an obstacle %.2f m ahead for %d s", c.obstacle_m,
                           static_cast<int>(options_.blocked_timeout.count() / 1000)));
    return;
  }
  // Turning on the spot at the goal makes no distance progress.
  const bool turning_at_goal = c.waypoint + 1 == follower_->path().waypoints.size() &&
                               distance < options_.follower.goal_tolerance_m * 2;
  if (!blocked && !turning_at_goal && now - progress_at_ >= options_.stall_timeout) {
    Finish(NavigationState::kFailed,
           absl::StrFormat("no progress towards waypoint %d for %d s", static_cast<int>(c.waypoint),
                           static_cast<int>(options_.stall_timeout.count() / 1000)));
    return;
  }
  if (absl::Status s = base_->SetVelocity({c.v_mps, c.omega_radps}, now); !s.ok()) {
    Finish(NavigationState::kFailed, absl::StrCat("the base refused a command: ", s.message()));
    return;
  }
  Publish();
}

}  // namespace seekmap::runtime
