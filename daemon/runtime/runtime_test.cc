#include "daemon/runtime/runtime.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "daemon/runtime/sim_test_util.h"
#include "daemon/runtime/tasks/coverage_tour_task.h"
#include "drivers/sim/simulator.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace seekmap::runtime {
namespace {

using ::testing::HasSubstr;

TEST(RuntimeTest, WithoutDevicesTheLoopsRunIdle) {
  auto r = Runtime::Create(RuntimeOptions(), drivers::DeviceSet(), {}, MappingState());
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE((*r)->Start().ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  const auto loops = (*r)->LoopStatsNow();
  ASSERT_EQ(loops.size(), 2u);  // no tasks: no task loop
  EXPECT_EQ(loops[0].name, "sensor_intake");
  EXPECT_EQ(loops[1].name, "mapping");
  EXPECT_TRUE((*r)->UnhealthyLoops().empty());
  EXPECT_EQ((*r)->intake().Status()->state, drivers::StreamState::kIdle);
  EXPECT_TRUE((*r)->Stop());
}

TEST(RuntimeTest, ADeviceThatCannotBeConfiguredIsNamed) {
  drivers::SimulatorOptions sim;
  sim.floor_plan_path = "/nonexistent/plan.png";
  auto r =
      Runtime::Create(RuntimeOptions(), drivers::CreateSimulatorDevices(sim), {}, MappingState());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(r.status().message()), HasSubstr("sim laser: "));
  EXPECT_THAT(std::string(r.status().message()), HasSubstr("/nonexistent/plan.png"));
}

TEST(RuntimeTest, TheTourDrivesTheSimulatedBaseAndStopStopsIt) {
  drivers::SimulatorOptions sim;
  sim.speed = 20.0;
  std::shared_ptr<drivers::Simulator> simulator;
  drivers::DeviceSet devices = drivers::CreateSimulatorDevices(sim, &simulator);
  drivers::MobileBaseInterface* base = devices.base.get();
  std::vector<std::unique_ptr<TaskInterface>> tasks;
  tasks.push_back(std::make_unique<CoverageTourTask>(simulator, base, sim.explorer));
  auto r = Runtime::Create(RuntimeOptions(), std::move(devices), std::move(tasks), MappingState());
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE((*r)->Start().ok());
  EXPECT_EQ((*r)->LoopStatsNow().size(), 3u);
  // The robot drives: SLAM's pose leaves the start.
  double moved = 0.0;
  for (int i = 0; i < 100 && moved < 0.3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto status = (*r)->mapper().status();
    moved = std::hypot(status->pose.x, status->pose.y);
  }
  EXPECT_GE(moved, 0.3);
  EXPECT_EQ((*r)->mapper().status()->mode, MappingMode::kMapping);
  EXPECT_GT((*r)->intake().Status()->laser_scans, 0u);
  EXPECT_TRUE((*r)->Stop());
  EXPECT_EQ(base->commanded().v_mps, 0.0);
  EXPECT_EQ(base->state(), drivers::LifecycleState::kFinalized);
}

using testing::PostGoal;

TEST(RuntimeTest, TheNavigatorDrivesTheSimulatedBaseToAGoalAndRefusesBadOnes) {
  drivers::SimulatorOptions sim;
  sim.speed = 4.0;
  std::shared_ptr<drivers::Simulator> simulator;
  RuntimeOptions options;
  options.mapper.products_period = std::chrono::milliseconds(200);
  auto r = Runtime::Create(options, drivers::CreateSimulatorDevices(sim, &simulator), {},
                           MappingState());
  ASSERT_TRUE(r.ok()) << r.status();
  Navigator* navigator = (*r)->navigator();
  ASSERT_NE(navigator, nullptr);
  ASSERT_TRUE((*r)->Start().ok());
  for (int i = 0; i < 200 && (*r)->mapper().products()->grid.width == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_GT((*r)->mapper().products()->grid.width, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  // 1.5 m ahead along the hall, ending turned by 90 degrees.
  const sensors::Pose2 start = (*r)->mapper().status()->pose;
  const sensors::Pose2 true_start = simulator->Truth().robot_pose;
  const NavigationGoal goal{start.x + 1.5 * std::cos(start.theta),
                            start.y + 1.5 * std::sin(start.theta), start.theta + M_PI / 2};
  absl::StatusOr<uint64_t> id = PostGoal(navigator, goal);
  ASSERT_TRUE(id.ok()) << id.status();
  std::shared_ptr<const NavigatorStatus> status;
  for (int i = 0; i < 600; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    status = navigator->status();
    if (status->state != NavigationState::kDriving) break;
  }
  ASSERT_EQ(status->state, NavigationState::kArrived) << status->message;
  EXPECT_EQ(status->goal_id, *id);
  const sensors::Pose2 end = (*r)->mapper().status()->pose;
  EXPECT_NEAR(std::hypot(end.x - goal.x_m, end.y - goal.y_m), 0.0, 0.15);
  EXPECT_NEAR(std::remainder(end.theta - *goal.theta_rad, 2 * M_PI), 0.0, 0.1);
  // The true robot moved the same.
  const sensors::Pose2 true_end = simulator->Truth().robot_pose;
  EXPECT_NEAR(std::hypot(true_end.x - true_start.x, true_end.y - true_start.y), 1.5, 0.2);
  EXPECT_EQ((*r)->devices().base->commanded().v_mps, 0.0);

  // Unreachable goals and bad input name why; the robot stays.
  absl::StatusOr<uint64_t> outside = PostGoal(navigator, {start.x + 100.0, start.y, std::nullopt});
  EXPECT_EQ(outside.status().code(), absl::StatusCode::kNotFound) << outside.status();
  EXPECT_THAT(std::string(outside.status().message()), HasSubstr("goal"));
  absl::StatusOr<uint64_t> nan = PostGoal(navigator, {std::nan(""), 0.0, std::nullopt});
  EXPECT_EQ(nan.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(navigator->status()->state, NavigationState::kArrived);
  EXPECT_TRUE((*r)->Stop());
}

TEST(RuntimeTest, TheNavigatorWaitsForTheTour) {
  drivers::SimulatorOptions sim;
  sim.speed = 4.0;
  std::shared_ptr<drivers::Simulator> simulator;
  drivers::DeviceSet devices = drivers::CreateSimulatorDevices(sim, &simulator);
  std::vector<std::unique_ptr<TaskInterface>> tasks;
  tasks.push_back(std::make_unique<CoverageTourTask>(simulator, devices.base.get(), sim.explorer));
  auto r = Runtime::Create(RuntimeOptions(), std::move(devices), std::move(tasks), MappingState());
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE((*r)->Start().ok());
  absl::StatusOr<uint64_t> refused = PostGoal((*r)->navigator(), {1.0, 1.0, std::nullopt});
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(refused.status().message()), HasSubstr("coverage tour"));
  EXPECT_TRUE((*r)->Stop());
}

// A textured box taught from image + mask, as LoadObject gives it.
LoadedObject TexturedBox() {
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar::all(120));
  cv::Mat mask(480, 640, CV_8U, cv::Scalar(0));
  const cv::Rect box(240, 160, 160, 120);
  cv::RNG rng(5);
  cv::Mat texture(box.size(), CV_8UC3);
  rng.fill(texture, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 2.0);
  texture.copyTo(image(box));
  mask(box).setTo(255);
  absl::StatusOr<TaughtObject> taught = TeachObject(
      "box", testing::Png(image), "", testing::Png(mask), false, ObjectPipelineOptions());
  EXPECT_TRUE(taught.ok()) << taught.status();
  return LoadObject(3, "box", *taught->model);
}

absl::StatusOr<uint64_t> StartSearch(SearchTask* search, const SearchRequest& request) {
  auto ticket = search->commands().Post<uint64_t>(
      [request](SearchTask& t) { return t.Start(request, std::chrono::steady_clock::now()); });
  return Await(ticket, std::chrono::seconds(5), "search");
}

absl::Status CancelSearch(SearchTask* search) {
  auto ticket = search->commands().Post<bool>([](SearchTask& t) -> absl::StatusOr<bool> {
    if (absl::Status s = t.Cancel(); !s.ok()) return s;
    return true;
  });
  return Await(ticket, std::chrono::seconds(5), "search").status();
}

TEST(RuntimeTest, TheSearchRefusesBadRequestsOneSearchAtATimeAndCancels) {
  drivers::SimulatorOptions sim;
  sim.speed = 4.0;
  RuntimeOptions options;
  options.mapper.products_period = std::chrono::milliseconds(200);
  auto r = Runtime::Create(options, drivers::CreateSimulatorDevices(sim), {}, MappingState());
  ASSERT_TRUE(r.ok()) << r.status();
  SearchTask* search = (*r)->search();
  ASSERT_NE(search, nullptr);
  ASSERT_TRUE((*r)->Start().ok());
  for (int i = 0; i < 200 && (*r)->mapper().products()->graph.nodes().empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (int i = 0; i < 200 && (*r)->mapper().products()->grid.width == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_FALSE((*r)->mapper().products()->graph.nodes().empty());

  EXPECT_EQ(CancelSearch(search).code(), absl::StatusCode::kFailedPrecondition) << "none runs";
  SearchRequest request;
  EXPECT_EQ(StartSearch(search, request).status().code(), absl::StatusCode::kInvalidArgument);
  LoadedObject modelless = TexturedBox();
  modelless.rfch.clear();
  request.objects = {modelless};
  absl::StatusOr<uint64_t> no_model = StartSearch(search, request);
  EXPECT_EQ(no_model.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(no_model.status().message()), HasSubstr("objects[0] (box)"));
  request.objects = {TexturedBox()};
  request.rooms = {navgraph::RoomId(999)};
  absl::StatusOr<uint64_t> no_room = StartSearch(search, request);
  EXPECT_EQ(no_room.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(no_room.status().message()), HasSubstr("room 999"));

  request.rooms.clear();
  absl::StatusOr<uint64_t> id = StartSearch(search, request);
  ASSERT_TRUE(id.ok()) << id.status();
  absl::StatusOr<uint64_t> second = StartSearch(search, request);
  EXPECT_EQ(second.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(second.status().message()), HasSubstr("is running"));
  EXPECT_EQ(search->status()->state, SearchState::kRunning);
  EXPECT_TRUE(CancelSearch(search).ok());
  EXPECT_EQ(search->status()->state, SearchState::kCancelled);
  EXPECT_EQ(search->status()->search_id, *id);
  EXPECT_EQ(CancelSearch(search).code(), absl::StatusCode::kFailedPrecondition)
      << "a cancel of a finished search";

  // A camera fault during a search fails it with the reason.
  ASSERT_TRUE(StartSearch(search, request).ok());
  ASSERT_TRUE((*r)->devices().camera->Deactivate().ok());
  std::shared_ptr<const SearchStatus> failed = search->status();
  for (int i = 0; i < 100 && failed->state == SearchState::kRunning; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    failed = search->status();
  }
  EXPECT_EQ(failed->state, SearchState::kFailed);
  EXPECT_THAT(failed->message, HasSubstr("the camera is inactive"));
  EXPECT_TRUE((*r)->Stop());
}

}  // namespace
}  // namespace seekmap::runtime
