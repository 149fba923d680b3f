#ifndef SEEKMAP_DRIVERS_SIM_SIMULATOR_H_
#define SEEKMAP_DRIVERS_SIM_SIMULATOR_H_

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "core/sensors/sensor_types.h"
#include "drivers/interfaces/device_set.h"
#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/explorer.h"
#include "drivers/sim/laser_sim.h"
#include "drivers/sim/sim_robot.h"
#include "drivers/sim/world.h"

namespace seekmap::drivers {

// The simulated pan-tilt-zoom unit: the Canon VC-C4's range of motion.
struct SimPtzOptions {
  double min_pan_deg = -98.0, max_pan_deg = 98.0;
  double min_tilt_deg = -30.0, max_tilt_deg = 88.0;
  double min_zoom = 1.0, max_zoom = 16.0;
  double max_pan_speed_degps = 90.0;
  double max_tilt_speed_degps = 70.0;
  // Zoom factor change per second (1x to 16x in 2 s).
  double zoom_rate_per_s = 4.0;

  absl::Status Validate() const;  // InvalidArgument naming "ptz.<field>"
};

// The simulated camera on the pan-tilt unit: a pinhole camera that renders
// the world (sim::CameraRenderer) from the robot's true pose.
struct SimCameraOptions {
  int width_px = 640;
  int height_px = 480;
  double horizontal_fov_deg = 47.5;  // VC-C4 at 1x
  double frame_rate_hz = 10.0;
  // Height of the camera's centre above the floor, metres (on the robot's
  // centre).
  double mount_height_m = 1.1;
  // The autofocus: frames are blurred while the camera or the robot moves
  // and for focus_time_s after (the seed's failure mode), with a Gaussian
  // of blur_sigma_px.
  double focus_time_s = 0.8;
  double blur_sigma_px = 2.5;
  // Zero-mean Gaussian image noise, grey levels (seeded per frame).
  double noise_sigma = 2.0;

  absl::Status Validate() const;  // InvalidArgument naming "camera.<field>"
};

// An object the camera may see: a KO8 object by name standing at a point.
struct SimSceneObject {
  std::string name;  // a folder of <photos_dir>/ko8_views/train
  double x_m = 0.0, y_m = 0.0;
  // The height of its base; negative = on whatever furniture is under
  // (x_m, y_m), else on the floor.
  double z_m = -1.0;
  double yaw_deg = 0.0;  // which way its front faces
};

// What the camera sees besides the walls.
struct SimSceneOptions {
  // The real-data objects folder (ko8_views/train and ko8_single/negative
  // under it). Empty: flat-coloured surfaces, and no objects may be placed.
  std::string photos_dir;
  // How many of the negative kitchen photographs texture the walls and
  // furniture (chosen by the seed), in [1, 100].
  int textures = 24;
  double wall_height_m = 2.5;
  std::vector<SimSceneObject> objects;

  absl::Status Validate() const;  // InvalidArgument naming "scene.<field>"
};

struct SimulatorOptions {
  // World: empty = sim::World::BuiltInFlat(); else a floor-plan image (see
  // sim::World::FromImage) with this resolution, metres per pixel (default
  // 0.05, the IPA maps').
  std::string floor_plan_path;
  double floor_plan_resolution_m = 0.05;
  // Seeds the odometry and laser noise (derived streams). Default 1.
  uint64_t seed = 1;
  // Simulated seconds per wall-clock second, in [0, 1000]; 0 = as fast as
  // the consumer takes messages (bounded by Read's max_messages) and, with a
  // driver attached, as fast as it commands (see driver_period_s). Default 1.
  double speed = 1.0;
  // Physics / control step, seconds, in (0, 0.1]. Default 0.01. The
  // odometry and laser rates must not exceed 1 / time_step_s.
  double time_step_s = 0.01;
  // Odometry messages per simulated second. Default 20.
  double odometry_rate_hz = 20.0;
  // The control period of an attached driver (AttachDriver: the coverage
  // tour), simulated seconds, rounded to whole time steps: the simulation
  // runs in lockstep with it, one period per command, and waits at each
  // period's start for the driver's command. The driver's decisions then
  // depend on simulated time only, so a run repeats whatever the threads'
  // timing, and a driver on a 10 ms loop bounds the speed to about
  // driver_period_s / 10 ms times real time. Default 0.1; in
  // [time_step_s, 1].
  double driver_period_s = 0.1;
  // The base's command watchdog (BaseLimits::command_timeout), wall-clock
  // milliseconds. Default 500.
  int command_timeout_ms = 500;
  // Start pose in the world frame (metres, radians). Default: the free cell
  // closest to the map centre in the largest region the robot can drive in
  // (sim::Explorer::DefaultStartPose with explorer.safety_margin_m), heading
  // 0. Must have clearance >= robot.radius_m.
  std::optional<sensors::Pose2> start_pose;
  // The simulation ends (kFinished) at this simulated time, seconds, or
  // earlier when its driver ends the scenario (EndScenario). Default 14400
  // (4 h; the largest IPA map, office_g_furnitures, takes ~1.5 h to tour).
  double max_duration_s = 14400.0;
  sim::SimRobotOptions robot;  // incl. odometry noise
  sim::LaserSimOptions laser;
  SimPtzOptions ptz;
  SimCameraOptions camera;
  // Furniture: the built-in flat's own (sim::World::BuiltInFlatFurniture);
  // a floor plan's is part of its walls.
  SimSceneOptions scene;
  // Only for the default start pose's clearance (explorer.safety_margin_m)
  // and the coverage tour (sim::CoverageTour); explorer.robot_radius_m is
  // overridden with robot.radius_m.
  sim::ExplorerOptions explorer;

  // OK, or InvalidArgument naming the first bad field.
  absl::Status Validate() const;
};

// True pose of the robot when a scan was emitted (evaluation ground truth).
struct SimulatedScanTruth {
  double timestamp_s = 0.0;
  sensors::Pose2 robot_pose;  // world frame
  sensors::Pose2 laser_pose;  // world frame
};

// What the simulator's own driver (sim::CoverageTour, a stand-in for whoever
// steers the real robot) may know that the system under test never sees:
// the world and the true poses.
struct SimTruth {
  double time_s = 0.0;
  sensors::Pose2 robot_pose;  // world frame
  bool collided = false;
  // Control periods whose start the simulation has reached (1 at the
  // start): with a driver attached it waits there for the next command.
  uint64_t periods_reached = 0;
};
struct SimObservation {
  sensors::Pose2 laser_pose;  // TRUE laser pose, world frame
  sensors::LaserScan scan;
};

// A simulated robot in a 2D world (sim::World): a differential-drive base
// with noisy wheel odometry (sim::SimRobot), an LMS200-like laser
// (sim::LaserSim), a pan-tilt-zoom unit with the VC-C4's limits and a camera
// (blank frames for now). It is the sensor stream of its laser and base, and
// its devices (CreateSimulatorDevices) implement the four device interfaces.
//
// Time: simulated time starts at 0 when the first device is activated and
// advances in fixed steps of time_step_s inside Read. Pacing: with `start`
// that activation's time, the simulation runs up to speed * (now - start)
// seconds; at speed 0 until max_messages messages are produced (and, while
// a driver commands the base, command_lead_s past its last command). Each
// step applies the base's commanded velocity (zero unless commanded; the
// base's watchdog stops it when commands stop), moves the robot and the
// pan-tilt-zoom unit, then emits an OdometryReading every 1 /
// odometry_rate_hz (base active) and a LaserScan every 1 / scan_rate_hz
// (laser active), both at t = 0 too, and a camera frame every 1 /
// frame_rate_hz (camera active). An attached driver (the coverage tour, on
// the runtime's task loop) steers in lockstep: each of its commands holds
// for one driver_period_s, and the simulation waits at the start of the next
// period until the next command came (see driver_period_s). Without one,
// the base's command watchdog stops a base whose commands stop. Messages carry timestamp_s =
// simulated seconds and timestamp_text = "%.6f" of it. OdometryReading.pose is the odometry pose
// (odometry frame = world frame at start, drifting); tv/rv the true velocities. LaserScan has
// has_poses, robot_pose = the odometry pose, laser_pose = robot_pose composed with the laser mount,
// ranges at max_range_m = no return.
//
// Status: kRunning from activation until the scenario ends (EndScenario or
// max_duration_s) and all produced messages are emitted, then kFinished.
// fraction = what the driver reports (SetScenarioProgress: the tour's
// coverage). time_s = simulated time of the last emitted message.
//
// Thread-safety: Read, status(), scan_truth() belong to the intake thread;
// the truth accessors and the scenario calls to the driver's thread; the
// devices' calls as in their interfaces. The parts the threads share are
// guarded.
class Simulator final : public SensorStreamInterface {
 public:
  explicit Simulator(const SimulatorOptions& options);
  ~Simulator() override;

  // Validates the options (InvalidArgument naming the field), loads the
  // world (errors name the file) and checks the start pose. Once; later
  // calls repeat the first result. Every device's Configure calls it.
  absl::Status Configure();

  void Read(SteadyTime now, size_t max_messages, std::vector<sensors::SensorMessage>* out) override;
  StreamStatus status() const override;

  // "<world name> (W x H m)"; valid after Configure.
  std::string Description() const;
  const SimulatorOptions& options() const { return options_; }

  // For the driver (valid after Configure; the world is immutable).
  const sim::World& world() const { return *world_; }
  // The camera's world: the furniture and the placed objects (their true
  // positions) and the renderer (valid after Configure).
  const sim::CameraRenderer& renderer() const { return *renderer_; }
  // Where the camera is and looks with the robot at `robot` (world frame)
  // and the pan-tilt-zoom unit at `ptz`.
  sim::CameraView CameraViewAt(const sensors::Pose2& robot, const PtzPose& ptz) const;
  sensors::Pose2 start_pose() const { return start_; }
  SimTruth Truth() const;
  // A driver steers from now on: the simulation runs in lockstep with its
  // commands (driver_period_s), and the observations of every emitted scan
  // are kept for it (without a driver none are: they would pile up).
  void AttachDriver() { driver_attached_.store(true); }
  // Moves the observations of the scans emitted since the last call into
  // `out` (appended), oldest first.
  void TakeObservations(std::vector<SimObservation>* out);
  void SetScenarioProgress(double fraction);
  // The scenario is over: no more steps; kFinished once emitted.
  void EndScenario();

  // Evaluation ground truth (intake thread): the true poses of every emitted
  // scan, in emission order (about 40 bytes per scan).
  const std::vector<SimulatedScanTruth>& scan_truth() const { return scan_truth_; }
  std::optional<SimulatedScanTruth> last_scan_truth() const;
  double sim_time_s() const { return steps_ * options_.time_step_s; }

  // Device plumbing (simulator.cc's devices).
  struct DeviceState;
  DeviceState& devices() { return *devices_; }

 private:
  struct Pending {
    double time_s;
    sensors::SensorMessage message;
    std::optional<SimulatedScanTruth> truth;  // scans only
  };

  void Start(SteadyTime now);
  void EmitDue(SteadyTime now);
  void Advance(SteadyTime now);
  // With a driver attached: at the start of a control period, takes the
  // driver's command for it, or false when none came yet (wait).
  bool TakeDriverCommand();

  const SimulatorOptions options_;
  std::unique_ptr<DeviceState> devices_;

  // Set once by Configure (controlling thread) before any Read.
  absl::Mutex configure_mu_;
  bool configured_ = false;
  absl::Status configure_status_;
  std::unique_ptr<sim::World> world_;
  sensors::Pose2 start_;
  std::unique_ptr<sim::SimRobot> robot_;
  std::unique_ptr<sim::LaserSim> laser_;
  std::unique_ptr<sim::CameraRenderer> renderer_;
  int64_t steps_per_odometry_ = 1;
  int64_t steps_per_scan_ = 1;
  int64_t steps_per_frame_ = 1;
  int64_t steps_per_period_ = 1;

  // Intake-thread state.
  bool started_ = false;
  SteadyTime start_time_;
  int64_t steps_ = 0;
  bool done_ = false;
  std::deque<Pending> pending_;
  std::vector<SimulatedScanTruth> scan_truth_;
  double last_emitted_s_ = 0.0;
  uint64_t messages_ = 0;
  uint64_t laser_scans_ = 0;
  uint64_t odometry_readings_ = 0;
  // Simulated time of the last motion of the robot or the camera.
  double last_motion_s_ = -1e9;

  // Shared with the driver's thread.
  std::atomic<bool> driver_attached_{false};
  mutable absl::Mutex truth_mu_;
  SimTruth truth_ ABSL_GUARDED_BY(truth_mu_);
  std::vector<SimObservation> observations_ ABSL_GUARDED_BY(truth_mu_);
  double progress_ ABSL_GUARDED_BY(truth_mu_) = 0.0;
  bool scenario_over_ ABSL_GUARDED_BY(truth_mu_) = false;
};

// The simulator's devices: laser "laser", base "base", pan-tilt-zoom "ptz"
// and camera "camera" (driver "sim"), all on one Simulator, which is the
// stream of the laser and the base. Configure of any of them configures the
// simulator; activating the first starts its clock. The base is drivable
// with the robot's speed limits and a command watchdog of
// command_timeout_ms. `simulator` (may be null) receives the simulator for
// its driver (sim::CoverageTour) and for evaluation.
DeviceSet CreateSimulatorDevices(const SimulatorOptions& options,
                                 std::shared_ptr<Simulator>* simulator = nullptr);

}  // namespace seekmap::drivers

#endif  // SEEKMAP_DRIVERS_SIM_SIMULATOR_H_
