// Helpers for the runtime's tests on the simulator (tests only).
#ifndef SEEKMAP_DAEMON_RUNTIME_SIM_TEST_UTIL_H_
#define SEEKMAP_DAEMON_RUNTIME_SIM_TEST_UTIL_H_

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "daemon/runtime/runtime.h"
#include "daemon/runtime/tasks/coverage_tour_task.h"
#include "drivers/sim/simulator.h"
#include "opencv2/imgcodecs.hpp"

namespace seekmap::runtime::testing {

// The real-data objects folder ($SEEKMAP_DATA or the build's default).
inline std::string ObjectsDir() {
  const char* env = std::getenv("SEEKMAP_DATA");
  return std::string(env != nullptr && env[0] != '\0' ? env : SEEKMAP_DATA_DEFAULT) + "/objects";
}

inline std::string Png(const cv::Mat& image) {
  std::vector<uint8_t> bytes;
  cv::imencode(".png", image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

// A runtime on the simulator whose coverage tour maps the world and then
// leaves the simulation running (for goals and searches); products every
// 500 ms.
inline absl::StatusOr<std::unique_ptr<Runtime>> RuntimeAfterTour(
    const drivers::SimulatorOptions& sim, std::shared_ptr<drivers::Simulator>* simulator) {
  drivers::DeviceSet devices = drivers::CreateSimulatorDevices(sim, simulator);
  std::vector<std::unique_ptr<TaskInterface>> tasks;
  tasks.push_back(std::make_unique<CoverageTourTask>(*simulator, devices.base.get(), sim.explorer,
                                                     /*end_scenario=*/false));
  RuntimeOptions options;
  options.mapper.products_period = std::chrono::milliseconds(500);
  return Runtime::Create(options, std::move(devices), std::move(tasks), MappingState());
}

// Posts a goal to the navigator and waits for its answer.
inline absl::StatusOr<uint64_t> PostGoal(Navigator* navigator, const NavigationGoal& goal) {
  auto ticket = navigator->commands().Post<uint64_t>(
      [goal](Navigator& n) { return n.StartGoal(goal, std::chrono::steady_clock::now()); });
  return Await(ticket, std::chrono::seconds(5), "navigator");
}

}  // namespace seekmap::runtime::testing

#endif  // SEEKMAP_DAEMON_RUNTIME_SIM_TEST_UTIL_H_
