#include "daemon/runtime/runtime.h"

#include <chrono>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "daemon/runtime/tasks/coverage_tour_task.h"
#include "drivers/sim/simulator.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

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

}  // namespace
}  // namespace seekmap::runtime
