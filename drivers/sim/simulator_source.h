#ifndef SEEKMAP_DRIVERS_SIM_SIMULATOR_SOURCE_H_
#define SEEKMAP_DRIVERS_SIM_SIMULATOR_SOURCE_H_

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/sensors/sensor_source.h"
#include "core/sensors/sensor_types.h"
#include "drivers/sim/explorer.h"
#include "drivers/sim/laser_sim.h"
#include "drivers/sim/sim_robot.h"
#include "drivers/sim/world.h"

namespace seekmap::drivers {

struct SimulatorOptions {
  // World: empty = sim::World::BuiltInFlat(); else a floor-plan image (see
  // sim::World::FromImage) with this resolution, metres per pixel (default
  // 0.05, the IPA maps').
  std::string floor_plan_path;
  double floor_plan_resolution_m = 0.05;
  // Seeds the odometry and laser noise (derived streams). Default 1.
  uint64_t seed = 1;
  // Simulated seconds per wall-clock second, in [0, 1000]; 0 = as fast as
  // the consumer takes messages (bounded only by Poll's max_messages), like
  // the replay. Default 1.
  double speed = 1.0;
  // Physics / control step, seconds, in (0, 0.1]. Default 0.01. The
  // odometry and laser rates must not exceed 1 / time_step_s.
  double time_step_s = 0.01;
  // Odometry messages per simulated second. Default 20.
  double odometry_rate_hz = 20.0;
  // Start pose in the world frame (metres, radians). Default: the free cell
  // closest to the map centre in the largest region the robot can drive in
  // (sim::Explorer::DefaultStartPose), heading 0. Must have clearance >=
  // robot.radius_m.
  std::optional<sensors::Pose2> start_pose;
  // The simulation ends (kFinished) at this simulated time even when the
  // tour is not complete, seconds. Default 14400 (4 h; the largest IPA map,
  // office_g_furnitures, takes ~1.5 h).
  double max_duration_s = 14400.0;
  sim::SimRobotOptions robot;  // incl. odometry noise
  sim::LaserSimOptions laser;
  // explorer.robot_radius_m is overridden with robot.radius_m.
  sim::ExplorerOptions explorer;
};

// True pose of the robot when a scan was emitted (evaluation ground truth).
struct SimulatedScanTruth {
  double timestamp_s = 0.0;
  sensors::Pose2 robot_pose;  // world frame
  sensors::Pose2 laser_pose;  // world frame
};

// A simulated robot touring a 2D world (sim::World) with a coverage
// explorer (sim::Explorer), emitting wheel odometry and SICK-LMS200-like
// scans as a SensorSourceInterface.
//
// Time: simulated time starts at 0 at Start and advances in fixed steps of
// time_step_s inside Poll. Pacing: with `start` the time given to Start, the
// simulation runs up to speed * (now - start) seconds; at speed 0 it runs
// until max_messages messages are produced. Each step moves the robot, then
// emits an OdometryReading every 1 / odometry_rate_hz and a LaserScan every
// 1 / laser.scan_rate_hz (both at t = 0 too). Messages carry
// timestamp_s = simulated seconds since Start and timestamp_text = "%.6f" of
// it. OdometryReading.pose is the odometry pose (odometry frame = world frame
// at start, drifting); tv/rv are the robot's true velocities. LaserScan has
// has_poses = true, robot_pose = the odometry pose, laser_pose = robot_pose
// composed with the laser mount, ranges at max_range_m = no return.
//
// Ground truth: scan_truth() holds the true robot and laser poses of every
// emitted scan, in emission order (about 40 bytes per scan: 0.7 MB per hour
// at 5 Hz).
//
// Progress: kind "sim", description "<world name> (W x H m)"; kRunning from
// Start until the explorer has finished (or max_duration_s passed) and all
// produced messages are emitted, then kFinished. fraction = explored /
// reachable free area (sim::Explorer::coverage). log_time_s = simulated time
// of the last emitted message; messages / laser_scans / odometry_readings
// count emitted messages (a scan is not also counted as odometry).
//
// Thread-safety: not thread-safe; owned and called by one thread.
class SimulatorSource final : public sensors::SensorSourceInterface {
 public:
  // Validates the options (InvalidArgument naming the field, e.g.
  // "speed must be ..."), loads the world (errors name the file), checks the
  // start pose and plans the tour.
  static absl::StatusOr<std::unique_ptr<SimulatorSource>> Create(const SimulatorOptions& options);

  // Starts pacing at `now`. Calls after the first are ignored.
  void Start(std::chrono::steady_clock::time_point now) override;

  // Appends the messages due at `now`, at most max_messages. Does nothing
  // before Start and once kFinished.
  void Poll(std::chrono::steady_clock::time_point now, size_t max_messages,
            std::vector<sensors::SensorMessage>* out) override;

  sensors::SourceProgress Progress() const override;

  const sim::World& world() const { return *world_; }
  const sim::SimRobot& robot() const { return *robot_; }
  const sim::Explorer& explorer() const { return *explorer_; }
  double sim_time_s() const { return steps_ * options_.time_step_s; }
  const std::vector<SimulatedScanTruth>& scan_truth() const { return scan_truth_; }
  // The true pose of the last emitted scan; nullopt before the first.
  std::optional<SimulatedScanTruth> last_scan_truth() const;

 private:
  struct Pending {
    double time_s;
    sensors::SensorMessage message;
    std::optional<SimulatedScanTruth> truth;  // scans only
  };

  SimulatorSource(const SimulatorOptions& options, std::unique_ptr<sim::World> world,
                  const sensors::Pose2& start);
  // Produces the messages of the current time (step 0) or advances one step.
  void EmitDue();
  void Advance();

  const SimulatorOptions options_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::SimRobot> robot_;
  std::unique_ptr<sim::LaserSim> laser_;
  std::unique_ptr<sim::Explorer> explorer_;
  const int64_t steps_per_odometry_;
  const int64_t steps_per_scan_;

  sensors::SourceState state_ = sensors::SourceState::kIdle;
  std::chrono::steady_clock::time_point start_;
  int64_t steps_ = 0;
  bool sim_done_ = false;
  std::deque<Pending> pending_;
  std::vector<SimulatedScanTruth> scan_truth_;
  double last_emitted_s_ = 0.0;
  uint64_t messages_ = 0;
  uint64_t laser_scans_ = 0;
  uint64_t odometry_readings_ = 0;
};

}  // namespace seekmap::drivers

#endif  // SEEKMAP_DRIVERS_SIM_SIMULATOR_SOURCE_H_
