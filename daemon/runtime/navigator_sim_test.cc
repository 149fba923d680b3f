// The navigator on the simulated flat after the whole coverage tour (about
// 20 s of wall time: label "integration").
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "daemon/runtime/sim_test_util.h"
#include "gtest/gtest.h"

namespace seekmap::runtime {
namespace {

using testing::PostGoal;

// The whole chain on the simulated flat: the tour maps it and the
// simulation goes on; then a goal in another room is reached over the
// navigation graph through its door.
TEST(NavigatorSimTest, AfterTheTourTheNavigatorDrivesIntoAnotherRoomThroughItsDoor) {
  drivers::SimulatorOptions sim;
  sim.speed = 0.0;  // as fast as the lockstep allows
  std::shared_ptr<drivers::Simulator> simulator;
  auto r = testing::RuntimeAfterTour(sim, &simulator);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE((*r)->Start().ok());
  Navigator* navigator = (*r)->navigator();
  const auto started = std::chrono::steady_clock::now();
  absl::StatusOr<uint64_t> id = absl::UnknownError("not tried");
  // The office (world 8.0, 2.0; the map frame starts at the robot's true
  // start pose); the tour ends in the kitchen, across the hall.
  const sensors::Pose2 s0 = simulator->start_pose();
  const double c = std::cos(s0.theta), sn = std::sin(s0.theta);
  const double wx = 8.0 - s0.x, wy = 2.0 - s0.y;
  const NavigationGoal goal{c * wx + sn * wy, -sn * wx + c * wy, std::nullopt};
  while (std::chrono::steady_clock::now() - started < std::chrono::minutes(4)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    id = PostGoal(navigator, goal);
    if (id.ok()) break;
    ASSERT_EQ(id.status().code(), absl::StatusCode::kFailedPrecondition) << id.status();
  }
  ASSERT_TRUE(id.ok()) << id.status();
  const double tour_s = simulator->Truth().time_s;
  std::shared_ptr<const NavigatorStatus> status = navigator->status();
  bool via_door = false;
  for (const navigation::Waypoint& w : status->path.waypoints) {
    via_door =
        via_door || (w.node.valid() && (*r)->mapper().products()->graph.node(w.node).IsDoor());
  }
  for (int i = 0; i < 1200 && status->state == NavigationState::kDriving; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    status = navigator->status();
  }
  const sensors::Pose2 at = (*r)->mapper().status()->pose;
  ASSERT_EQ(status->state, NavigationState::kArrived)
      << NavigationStateName(status->state) << ": " << status->message << "; at (" << at.x << ", "
      << at.y << ", " << at.theta << ") going to waypoint " << status->waypoint << " of "
      << status->path.waypoints.size() << " (" << status->path.waypoints[status->waypoint].x_m
      << ", " << status->path.waypoints[status->waypoint].y_m << "), goal (" << goal.x_m << ", "
      << goal.y_m << "), tour " << tour_s << " s, now " << simulator->Truth().time_s << " s";
  const sensors::Pose2 truth = simulator->Truth().robot_pose;
  EXPECT_NEAR(truth.x, 8.0, 0.3) << "tour " << tour_s << " s, path of "
                                 << status->path.waypoints.size() << " waypoints";
  EXPECT_NEAR(truth.y, 2.0, 0.3);
  EXPECT_TRUE(via_door) << "the path passes a door node";
  EXPECT_TRUE((*r)->Stop());
}

}  // namespace
}  // namespace seekmap::runtime
