#ifndef SEEKMAP_DAEMON_RUNTIME_TASKS_NAVIGATOR_H_
#define SEEKMAP_DAEMON_RUNTIME_TASKS_NAVIGATOR_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/navigation/path_follower.h"
#include "core/navigation/path_planner.h"
#include "daemon/runtime/command_queue.h"
#include "daemon/runtime/snapshot.h"
#include "daemon/runtime/tasks/task.h"
#include "drivers/interfaces/mobile_base.h"

namespace seekmap::runtime {

class Mapper;
struct MapProducts;

struct NavigatorOptions {
  navigation::PlannerOptions planner;
  navigation::FollowerOptions follower;
  // Plans keep the robot's radius (follower.robot_radius_m) and this margin
  // from walls on the map, metres.
  double clearance_margin_m = 0.025;
  // A goal fails when the robot has been blocked for this long, or has not
  // come closer to the next waypoint for stall_timeout (wall clock).
  std::chrono::milliseconds blocked_timeout{15000};
  std::chrono::milliseconds stall_timeout{60000};

  absl::Status Validate() const;  // InvalidArgument naming the field
};

struct NavigationGoal {
  double x_m = 0.0;
  double y_m = 0.0;
  // The heading to end with (none: any).
  std::optional<double> theta_rad;
};

enum class NavigationState { kIdle, kDriving, kArrived, kFailed, kCancelled };
std::string_view NavigationStateName(NavigationState state);

// What the navigator is doing, published every cycle.
struct NavigatorStatus {
  NavigationState state = NavigationState::kIdle;
  // Increases with every goal accepted (0: none yet).
  uint64_t goal_id = 0;
  NavigationGoal goal;
  navigation::Path path;
  size_t waypoint = 0;
  bool blocked = false;
  // Why it failed, or what blocks it.
  std::string message;
};

// Drives the robot to goals in the map: plans over the navigation graph of
// the newest map products (navigation::PlanPath, checked on their
// clearance: the robot's radius and clearance_margin_m, computed with the
// products off the loops) from the mapper's pose, and follows the path
// (navigation::PathFollower) with the base, stopping for what the newest
// scan shows ahead. The same code drives the simulated base and a real one.
//
// While nothing else drives the base (`base_free`), it commands the base
// every cycle, a stop when idle (a simulator in lockstep waits for each
// command). A goal is refused while another task drives the base.
//
// Thread-safety: Cycle and the loop-thread methods on the task loop's
// thread (commands run there); commands() and status() from any thread.
class Navigator final : public TaskInterface {
 public:
  // `mapper` and `base` outlive the navigator; `base_free` tells whether
  // no other task drives the base now (task loop thread).
  Navigator(const Mapper* mapper, drivers::MobileBaseInterface* base,
            const NavigatorOptions& options, std::function<bool()> base_free);

  std::string name() const override { return "navigator"; }
  void Cycle(drivers::SteadyTime now) override;
  bool finished() const override { return false; }

  CommandQueue<Navigator>& commands() { return commands_; }
  std::shared_ptr<const NavigatorStatus> status() const { return status_.Get(); }

  // --- task loop thread (commands) ---
  // Plans at once and starts driving; the goal id. FailedPrecondition when
  // the base is not drivable or another task drives it, or there is no map
  // yet; NotFound when no path reaches the goal (naming why);
  // InvalidArgument for a non-finite goal.
  absl::StatusOr<uint64_t> StartGoal(const NavigationGoal& goal, drivers::SteadyTime now);
  // Stops the robot; OK also when idle.
  absl::Status Cancel();
  // OK when goals can be taken now, else the FailedPrecondition StartGoal
  // would return (no drivable base, another task drives it).
  absl::Status CanDrive() const;

 private:
  void Finish(NavigationState state, std::string message);
  void Publish();

  const Mapper* mapper_;
  drivers::MobileBaseInterface* base_;
  NavigatorOptions options_;
  std::function<bool()> base_free_;
  CommandQueue<Navigator> commands_{16};
  Snapshot<NavigatorStatus> status_;

  // Task loop state.
  NavigatorStatus current_;
  std::optional<navigation::PathFollower> follower_;
  drivers::SteadyTime blocked_since_{};
  drivers::SteadyTime progress_at_{};
  double best_distance_ = 0.0;
  size_t best_waypoint_ = 0;
};

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_TASKS_NAVIGATOR_H_
