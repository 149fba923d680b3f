#include "drivers/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/check.h"

namespace seekmap::drivers {
namespace {

using sensors::LaserScan;
using sensors::OdometryReading;
using sensors::Pose2;
using sensors::SensorMessage;

constexpr double kMaxSpeed = 1000.0;
constexpr double kMaxTimeStepS = 0.1;
// Slack of the due test, so that a message exactly at its due time is not
// held back by rounding.
constexpr double kPacingSlackS = 1e-9;
constexpr double kDegToRad = M_PI / 180.0;
// Below this (m/s, rad/s) the robot stands still for the camera's focus.
constexpr double kStillSpeed = 1e-3;

// SplitMix64 (Steele et al., OOPSLA 2014): independent seeds for the noise
// streams from one user seed.
uint64_t DeriveSeed(uint64_t seed, uint64_t stream) {
  uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

absl::Status InRange(double value, double lo, double hi, bool lo_open, const std::string& field) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (!ok) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " must be in ", lo_open ? "(" : "[", lo, ", ", hi, "], got ", value));
  }
  return absl::OkStatus();
}

int64_t StepsPer(double rate_hz, double time_step_s) {
  return std::max<int64_t>(1, std::llround(1.0 / (rate_hz * time_step_s)));
}

// Moves `value` towards `target` by at most `step`.
double Towards(double value, double target, double step) {
  if (std::abs(target - value) <= step) return target;
  return value + (target > value ? step : -step);
}

// Zoom changes multiplicatively: by at most `factor` per call.
double ZoomTowards(double value, double target, double factor) {
  if (target > value) return std::min(target, value * factor);
  return std::max(target, value / factor);
}

PtzLimits LimitsOf(const SimPtzOptions& o) {
  PtzLimits l;
  l.min_pan_rad = o.min_pan_deg * kDegToRad;
  l.max_pan_rad = o.max_pan_deg * kDegToRad;
  l.min_tilt_rad = o.min_tilt_deg * kDegToRad;
  l.max_tilt_rad = o.max_tilt_deg * kDegToRad;
  l.min_zoom = o.min_zoom;
  l.max_zoom = o.max_zoom;
  l.max_pan_speed_radps = o.max_pan_speed_degps * kDegToRad;
  l.max_tilt_speed_radps = o.max_tilt_speed_degps * kDegToRad;
  l.zoom_rate_per_s = o.zoom_rate_per_s;
  return l;
}

bool SamePose(const PtzPose& a, const PtzPose& b) {
  return a.pan_rad == b.pan_rad && a.tilt_rad == b.tilt_rad && a.zoom == b.zoom;
}

// The camera's world: the furniture (the built-in flat's), the negative
// photographs as textures (chosen by the seed) and the objects with their
// photographed views. Errors name the option and the file.
absl::StatusOr<std::unique_ptr<sim::CameraRenderer>> BuildScene(const SimulatorOptions& options,
                                                                const sim::World& world,
                                                                bool built_in_flat) {
  namespace fs = std::filesystem;
  const SimSceneOptions& scene = options.scene;
  std::vector<sim::Furniture> furniture;
  if (built_in_flat) furniture = sim::World::BuiltInFlatFurniture();
  std::vector<cv::Mat> textures;
  std::vector<sim::PlacedObject> objects;
  if (!scene.photos_dir.empty()) {
    const fs::path negative = fs::path(scene.photos_dir) / "ko8_single" / "negative";
    std::vector<std::string> files;
    std::error_code error;
    for (const auto& entry : fs::directory_iterator(negative, error)) {
      if (entry.path().extension() == ".jpg") files.push_back(entry.path().string());
    }
    if (files.empty()) {
      return absl::NotFoundError(
          absl::StrCat("scene.photos_dir: no photographs (*.jpg) in ", negative.string()));
    }
    std::sort(files.begin(), files.end());
    std::mt19937_64 rng(DeriveSeed(options.seed, 2));
    std::shuffle(files.begin(), files.end(), rng);
    files.resize(std::min<size_t>(files.size(), scene.textures));
    for (const std::string& file : files) {
      cv::Mat image = cv::imread(file, cv::IMREAD_COLOR);
      if (image.empty()) {
        return absl::InvalidArgumentError(absl::StrCat("scene.photos_dir: cannot decode ", file));
      }
      textures.push_back(std::move(image));
    }
    const sim::World walls = world.Without(furniture);
    std::map<std::string, std::shared_ptr<const sim::ObjectViews>> loaded;
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      const SimSceneObject& o = scene.objects[i];
      const std::string field = absl::StrCat("scene.objects[", i, "]");
      auto& views = loaded[o.name];
      if (views == nullptr) {
        absl::StatusOr<sim::ObjectViews> v = sim::LoadObjectViews(
            (fs::path(scene.photos_dir) / "ko8_views" / "train" / o.name).string(), o.name);
        if (!v.ok()) {
          return absl::Status(v.status().code(), absl::StrCat(field, ".name \"", o.name,
                                                              "\": ", v.status().message()));
        }
        views = std::make_shared<const sim::ObjectViews>(*std::move(v));
      }
      if (walls.IsOccupiedAt(o.x_m, o.y_m)) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "%s: (%.2f, %.2f) is inside a wall or outside %s", field, o.x_m, o.y_m, world.name()));
      }
      double z = o.z_m;
      if (z < 0.0) {
        z = 0.0;
        for (const sim::Furniture& f : furniture) {
          if (o.x_m >= f.x0_m && o.x_m <= f.x1_m && o.y_m >= f.y0_m && o.y_m <= f.y1_m) {
            z = std::max(z, f.height_m);
          }
        }
      }
      objects.push_back({views, o.x_m, o.y_m, z, o.yaw_deg * kDegToRad});
    }
  }
  sim::CameraRendererOptions render;
  render.wall_height_m = scene.wall_height_m;
  return std::make_unique<sim::CameraRenderer>(world, std::move(furniture), std::move(objects),
                                               std::move(textures), render);
}

}  // namespace

absl::Status SimPtzOptions::Validate() const {
  if (!(min_pan_deg <= 0 && max_pan_deg >= 0 && min_pan_deg >= -180 && max_pan_deg <= 180)) {
    return absl::InvalidArgumentError(
        "ptz.min_pan_deg, ptz.max_pan_deg: must bracket 0 in -180..180");
  }
  if (!(min_tilt_deg <= 0 && max_tilt_deg >= 0 && min_tilt_deg >= -90 && max_tilt_deg <= 90)) {
    return absl::InvalidArgumentError(
        "ptz.min_tilt_deg, ptz.max_tilt_deg: must bracket 0 in -90..90");
  }
  if (!(min_zoom >= 1.0 && max_zoom >= min_zoom && max_zoom <= 100.0)) {
    return absl::InvalidArgumentError(
        "ptz.min_zoom, ptz.max_zoom: must satisfy 1 <= min <= max <= 100");
  }
  if (auto s = InRange(max_pan_speed_degps, 0, 1000, true, "ptz.max_pan_speed_degps"); !s.ok()) {
    return s;
  }
  if (auto s = InRange(max_tilt_speed_degps, 0, 1000, true, "ptz.max_tilt_speed_degps"); !s.ok()) {
    return s;
  }
  return InRange(zoom_rate_per_s, 1.0, 1000, true, "ptz.zoom_rate_per_s");
}

absl::Status SimCameraOptions::Validate() const {
  if (width_px < 16 || height_px < 16 || width_px > 4096 || height_px > 4096) {
    return absl::InvalidArgumentError(
        absl::StrCat("camera.width_px, camera.height_px: must be in 16..4096, got ", width_px,
                     " x ", height_px));
  }
  if (auto s = InRange(horizontal_fov_deg, 0, 170, true, "camera.horizontal_fov_deg"); !s.ok()) {
    return s;
  }
  if (auto s = InRange(frame_rate_hz, 0, 100, true, "camera.frame_rate_hz"); !s.ok()) return s;
  if (auto s = InRange(mount_height_m, 0, 10, true, "camera.mount_height_m"); !s.ok()) return s;
  if (auto s = InRange(focus_time_s, 0, 60, false, "camera.focus_time_s"); !s.ok()) return s;
  if (auto s = InRange(blur_sigma_px, 0, 50, false, "camera.blur_sigma_px"); !s.ok()) return s;
  return InRange(noise_sigma, 0, 100, false, "camera.noise_sigma");
}

absl::Status SimSceneOptions::Validate() const {
  if (textures < 1 || textures > 100) {
    return absl::InvalidArgumentError(
        absl::StrCat("scene.textures must be in [1, 100], got ", textures));
  }
  if (auto s = InRange(wall_height_m, 0, 20, true, "scene.wall_height_m"); !s.ok()) return s;
  for (size_t i = 0; i < objects.size(); ++i) {
    const SimSceneObject& o = objects[i];
    const std::string field = absl::StrCat("scene.objects[", i, "]");
    if (o.name.empty() || o.name.find('/') != std::string::npos || o.name[0] == '.') {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".name must be a KO8 object's folder name, got \"", o.name, "\""));
    }
    if (!std::isfinite(o.x_m) || !std::isfinite(o.y_m) || !std::isfinite(o.z_m) ||
        !std::isfinite(o.yaw_deg)) {
      return absl::InvalidArgumentError(absl::StrCat(field, ": position must be finite"));
    }
    if (photos_dir.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ": objects need scene.photos_dir (the real-data objects folder)"));
    }
  }
  return absl::OkStatus();
}

absl::Status SimulatorOptions::Validate() const {
  if (auto s = InRange(speed, 0.0, kMaxSpeed, false, "speed"); !s.ok()) return s;
  if (auto s = InRange(time_step_s, 0.0, kMaxTimeStepS, true, "time_step_s"); !s.ok()) return s;
  const double max_rate = 1.0 / time_step_s;
  if (auto s = InRange(odometry_rate_hz, 0.0, max_rate, true, "odometry_rate_hz"); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(s.message(), " (at most 1 / time_step_s)"));
  }
  if (auto s = InRange(driver_period_s, time_step_s, 1.0, false, "driver_period_s"); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(s.message(), " (at least time_step_s)"));
  }
  if (command_timeout_ms < 10 || command_timeout_ms > 60000) {
    return absl::InvalidArgumentError(
        absl::StrCat("command_timeout_ms must be in [10, 60000], got ", command_timeout_ms));
  }
  if (auto s = InRange(max_duration_s, 0.0, 1e7, true, "max_duration_s"); !s.ok()) return s;
  if (!floor_plan_path.empty()) {
    if (auto s = InRange(floor_plan_resolution_m, 0.0, 10.0, true, "floor_plan_resolution_m");
        !s.ok()) {
      return s;
    }
  }
  if (auto s = robot.Validate(); !s.ok()) return s;
  if (auto s = laser.Validate(); !s.ok()) return s;
  if (laser.scan_rate_hz > max_rate) {
    return absl::InvalidArgumentError(absl::StrCat("laser.scan_rate_hz must be at most ", max_rate,
                                                   " (1 / time_step_s), got ", laser.scan_rate_hz));
  }
  if (auto s = ptz.Validate(); !s.ok()) return s;
  if (auto s = camera.Validate(); !s.ok()) return s;
  if (auto s = scene.Validate(); !s.ok()) return s;
  if (camera.frame_rate_hz > max_rate) {
    return absl::InvalidArgumentError(absl::StrCat("camera.frame_rate_hz must be at most ",
                                                   max_rate, " (1 / time_step_s), got ",
                                                   camera.frame_rate_hz));
  }
  sim::ExplorerOptions tour = explorer;
  tour.robot_radius_m = robot.radius_m;
  if (auto s = tour.Validate(); !s.ok()) return s;
  if (tour.view_range_m > laser.max_range_m) {
    return absl::InvalidArgumentError(
        absl::StrCat("explorer.view_range_m must not exceed laser.max_range_m (", laser.max_range_m,
                     "), got ", tour.view_range_m));
  }
  if (start_pose.has_value()) {
    const Pose2& p = *start_pose;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta)) {
      return absl::InvalidArgumentError("start_pose must be finite");
    }
  }
  return absl::OkStatus();
}

// What the devices and the simulator share across threads.
struct Simulator::DeviceState {
  explicit DeviceState(const SimulatorOptions& o)
      : watchdog(std::chrono::milliseconds(o.command_timeout_ms)), limits(LimitsOf(o.ptz)) {}

  std::atomic<bool> laser_active{false};
  std::atomic<bool> base_active{false};
  std::atomic<bool> ptz_active{false};
  std::atomic<bool> camera_active{false};
  // The simulated time, for the base's record of when a command came.
  std::atomic<double> sim_time_s{0.0};

  // The clock starts at the first activation (controlling thread) and is
  // taken over by the intake thread at its next Read.
  absl::Mutex start_mu;
  std::optional<SteadyTime> start_requested ABSL_GUARDED_BY(start_mu);

  absl::Mutex base_mu;
  VelocityCommand commanded ABSL_GUARDED_BY(base_mu);
  CommandWatchdog watchdog ABSL_GUARDED_BY(base_mu);
  // A command came since the simulation took the last one (lockstep).
  bool fresh_command ABSL_GUARDED_BY(base_mu) = false;
  uint64_t commands ABSL_GUARDED_BY(base_mu) = 0;
  std::atomic<uint64_t> collisions{0};
  std::atomic<uint64_t> scans{0};

  const PtzLimits limits;
  absl::Mutex ptz_mu;
  PtzPose ptz_pose ABSL_GUARDED_BY(ptz_mu);
  PtzPose ptz_target ABSL_GUARDED_BY(ptz_mu);
  uint64_t ptz_moves ABSL_GUARDED_BY(ptz_mu) = 0;

  // The newest frame as taken: its stamp and PTZ state (bgr empty), the
  // robot's true pose and whether it is out of focus. The camera renders it
  // when a client asks (rendering is the client's work, not the intake's).
  struct FrameState {
    std::shared_ptr<CameraFrame> frame;
    Pose2 robot;
    bool blurred = false;
  };
  std::atomic<std::shared_ptr<const FrameState>> frame_state;
  std::atomic<uint64_t> frames{0};
};

Simulator::Simulator(const SimulatorOptions& options)
    : options_(options), devices_(std::make_unique<DeviceState>(options)) {}

Simulator::~Simulator() = default;

absl::Status Simulator::Configure() {
  absl::MutexLock lock(&configure_mu_);
  if (configured_) return configure_status_;
  configured_ = true;
  configure_status_ = [&]() -> absl::Status {
    if (auto s = options_.Validate(); !s.ok()) return s;
    if (options_.floor_plan_path.empty()) {
      world_ = std::make_unique<sim::World>(sim::World::BuiltInFlat());
    } else {
      absl::StatusOr<sim::World> loaded =
          sim::World::FromImage(options_.floor_plan_path, options_.floor_plan_resolution_m);
      if (!loaded.ok()) return loaded.status();
      world_ = std::make_unique<sim::World>(*std::move(loaded));
    }
    if (options_.start_pose.has_value()) {
      start_ = *options_.start_pose;
      const double clearance = world_->ClearanceAtM(start_.x, start_.y);
      if (clearance < options_.robot.radius_m) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "start_pose (%.3f, %.3f) is not free in %s: clearance %.3f m < robot.radius_m %.3f m",
            start_.x, start_.y, world_->name(), clearance, options_.robot.radius_m));
      }
    } else {
      const std::optional<Pose2> found = sim::Explorer::DefaultStartPose(
          *world_, options_.robot.radius_m + options_.explorer.safety_margin_m);
      if (!found.has_value()) {
        return absl::FailedPreconditionError(absl::StrFormat(
            "%s has no free space for a robot of robot.radius_m %.3f m (+ "
            "explorer.safety_margin_m %.3f m)",
            world_->name(), options_.robot.radius_m, options_.explorer.safety_margin_m));
      }
      start_ = *found;
    }
    steps_per_odometry_ = StepsPer(options_.odometry_rate_hz, options_.time_step_s);
    steps_per_scan_ = StepsPer(options_.laser.scan_rate_hz, options_.time_step_s);
    steps_per_frame_ = StepsPer(options_.camera.frame_rate_hz, options_.time_step_s);
    steps_per_period_ = StepsPer(1.0 / options_.driver_period_s, options_.time_step_s);
    robot_ = std::make_unique<sim::SimRobot>(world_.get(), options_.robot, start_,
                                             DeriveSeed(options_.seed, 0));
    laser_ =
        std::make_unique<sim::LaserSim>(world_.get(), options_.laser, DeriveSeed(options_.seed, 1));
    absl::StatusOr<std::unique_ptr<sim::CameraRenderer>> renderer =
        BuildScene(options_, *world_, options_.floor_plan_path.empty());
    if (!renderer.ok()) return renderer.status();
    renderer_ = *std::move(renderer);
    absl::MutexLock truth_lock(&truth_mu_);
    truth_.robot_pose = start_;
    truth_.periods_reached = 1;
    return absl::OkStatus();
  }();
  return configure_status_;
}

sim::CameraView Simulator::CameraViewAt(const Pose2& robot, const PtzPose& ptz) const {
  const SimCameraOptions& c = options_.camera;
  sim::CameraView view;
  view.x_m = robot.x;
  view.y_m = robot.y;
  view.z_m = c.mount_height_m;
  view.yaw_rad = robot.theta + ptz.pan_rad;
  view.tilt_rad = ptz.tilt_rad;
  view.horizontal_fov_rad =
      2.0 * std::atan(std::tan(c.horizontal_fov_deg * kDegToRad / 2.0) / std::max(1.0, ptz.zoom));
  view.width_px = c.width_px;
  view.height_px = c.height_px;
  return view;
}

std::string Simulator::Description() const {
  if (world_ == nullptr) return "simulator (not configured)";
  return absl::StrFormat("%s (%.1f x %.1f m)", world_->name(), world_->width_m(),
                         world_->height_m());
}

SimTruth Simulator::Truth() const {
  absl::MutexLock lock(&truth_mu_);
  return truth_;
}

void Simulator::TakeObservations(std::vector<SimObservation>* out) {
  absl::MutexLock lock(&truth_mu_);
  for (SimObservation& o : observations_) out->push_back(std::move(o));
  observations_.clear();
}

void Simulator::SetScenarioProgress(double fraction) {
  absl::MutexLock lock(&truth_mu_);
  progress_ = std::clamp(fraction, 0.0, 1.0);
}

void Simulator::EndScenario() {
  absl::MutexLock lock(&truth_mu_);
  scenario_over_ = true;
}

void Simulator::Start(SteadyTime now) {
  started_ = true;
  start_time_ = now;
  EmitDue(now);  // t = 0
}

void Simulator::EmitDue(SteadyTime /*now*/) {
  DeviceState& d = *devices_;
  const double t = sim_time_s();
  const std::string text = absl::StrFormat("%.6f", t);
  const Pose2& odometry = robot_->odometry_pose();
  if (steps_ % steps_per_odometry_ == 0 && d.base_active.load()) {
    OdometryReading reading;
    reading.timestamp_s = t;
    reading.timestamp_text = text;
    reading.pose = odometry;
    reading.tv_mps = robot_->v_mps();
    reading.rv_radps = robot_->omega_radps();
    pending_.push_back({t, std::move(reading), std::nullopt});
  }
  if (steps_ % steps_per_scan_ == 0 && d.laser_active.load()) {
    const Pose2 true_laser = sim::Compose(robot_->true_pose(), laser_->mount());
    LaserScan scan;
    laser_->Scan(true_laser, &scan);
    scan.timestamp_s = t;
    scan.timestamp_text = text;
    scan.has_poses = true;
    scan.robot_pose = odometry;
    scan.laser_pose = sim::Compose(odometry, laser_->mount());
    if (driver_attached_.load()) {
      absl::MutexLock lock(&truth_mu_);
      observations_.push_back({true_laser, scan});
    }
    d.scans.fetch_add(1);
    pending_.push_back(
        {t, std::move(scan), SimulatedScanTruth{t, robot_->true_pose(), true_laser}});
  }
  if (steps_ % steps_per_frame_ == 0 && d.camera_active.load()) {
    auto state = std::make_shared<DeviceState::FrameState>();
    state->frame = std::make_shared<CameraFrame>();
    CameraFrame& frame = *state->frame;
    frame.timestamp_s = t;
    frame.sequence = d.frames.fetch_add(1) + 1;
    frame.has_ptz = true;
    {
      absl::MutexLock lock(&d.ptz_mu);
      frame.ptz.pose = d.ptz_pose;
      frame.ptz.target = d.ptz_target;
      frame.ptz.moving = !SamePose(d.ptz_pose, d.ptz_target);
    }
    state->robot = robot_->true_pose();
    state->blurred = t - last_motion_s_ < options_.camera.focus_time_s;
    d.frame_state.store(std::move(state));
  }
}

bool Simulator::TakeDriverCommand() {
  DeviceState& d = *devices_;
  absl::MutexLock lock(&d.base_mu);
  if (!d.fresh_command) return false;
  d.fresh_command = false;
  return true;
}

void Simulator::Advance(SteadyTime now) {
  DeviceState& d = *devices_;
  const bool driven = driver_attached_.load();
  VelocityCommand command;
  {
    absl::MutexLock lock(&d.base_mu);
    // In lockstep the simulation waits for its driver instead.
    if (!driven && d.watchdog.Expired(now)) d.commanded = {};
    if (d.base_active.load()) command = d.commanded;
  }
  robot_->SetCommand(command.v_mps, command.omega_radps);
  robot_->Step(options_.time_step_s);
  if (robot_->collided()) d.collisions.fetch_add(1);
  ++steps_;
  const double dt = options_.time_step_s;
  bool moved =
      std::abs(robot_->v_mps()) > kStillSpeed || std::abs(robot_->omega_radps()) > kStillSpeed;
  {
    absl::MutexLock lock(&d.ptz_mu);
    moved = moved || !SamePose(d.ptz_pose, d.ptz_target);
    d.ptz_pose.pan_rad =
        Towards(d.ptz_pose.pan_rad, d.ptz_target.pan_rad, d.limits.max_pan_speed_radps * dt);
    d.ptz_pose.tilt_rad =
        Towards(d.ptz_pose.tilt_rad, d.ptz_target.tilt_rad, d.limits.max_tilt_speed_radps * dt);
    d.ptz_pose.zoom =
        ZoomTowards(d.ptz_pose.zoom, d.ptz_target.zoom, std::pow(d.limits.zoom_rate_per_s, dt));
  }
  const double t = sim_time_s();
  if (moved) last_motion_s_ = t;
  d.sim_time_s.store(t);
  // The scans of this step are observed before the truth says the step was
  // reached: a driver that sees a new period sees all its observations.
  EmitDue(now);
  bool over = false;
  {
    absl::MutexLock lock(&truth_mu_);
    truth_.time_s = t;
    truth_.robot_pose = robot_->true_pose();
    truth_.collided = robot_->collided();
    if (steps_ % steps_per_period_ == 0) ++truth_.periods_reached;
    over = scenario_over_;
  }
  if (over || t >= options_.max_duration_s) done_ = true;
}

void Simulator::Read(SteadyTime now, size_t max_messages, std::vector<SensorMessage>* out) {
  DeviceState& d = *devices_;
  if (!started_) {
    std::optional<SteadyTime> start;
    {
      absl::MutexLock lock(&d.start_mu);
      start = d.start_requested;
    }
    if (!start.has_value() || robot_ == nullptr) return;
    Start(*start);
  }
  if (!d.laser_active.load() && !d.base_active.load()) return;
  if (!done_) {
    absl::MutexLock lock(&truth_mu_);
    if (scenario_over_) done_ = true;
  }
  const double target_s =
      options_.speed > 0.0
          ? options_.speed * std::chrono::duration<double>(now - start_time_).count() +
                kPacingSlackS
          : std::numeric_limits<double>::infinity();
  size_t emitted = 0;
  while (emitted < max_messages) {
    if (!pending_.empty()) {
      Pending& next = pending_.front();
      if (next.time_s > target_s) break;
      if (next.truth.has_value()) {
        scan_truth_.push_back(*next.truth);
        ++laser_scans_;
      } else {
        ++odometry_readings_;
      }
      ++messages_;
      last_emitted_s_ = next.time_s;
      out->push_back(std::move(next.message));
      pending_.pop_front();
      ++emitted;
      continue;
    }
    if (done_) break;
    if ((steps_ + 1) * options_.time_step_s > target_s) break;
    if (driver_attached_.load() && steps_ % steps_per_period_ == 0 && !TakeDriverCommand()) {
      break;  // lockstep: the driver has not commanded this period yet
    }
    Advance(now);
  }
}

StreamStatus Simulator::status() const {
  StreamStatus s;
  s.description = Description();
  s.state = !started_                     ? StreamState::kIdle
            : (done_ && pending_.empty()) ? StreamState::kFinished
                                          : StreamState::kRunning;
  {
    absl::MutexLock lock(&truth_mu_);
    s.fraction = progress_;
  }
  s.messages = messages_;
  s.laser_scans = laser_scans_;
  s.odometry_readings = odometry_readings_;
  s.speed = options_.speed;
  s.time_s = last_emitted_s_;
  return s;
}

std::optional<SimulatedScanTruth> Simulator::last_scan_truth() const {
  if (scan_truth_.empty()) return std::nullopt;
  return scan_truth_.back();
}

// --- devices -------------------------------------------------------------

namespace {

template <typename Interface>
class SimDevice : public LifecycleDevice<Interface> {
 public:
  SimDevice(std::shared_ptr<Simulator> sim, const char* name, std::atomic<bool>* active)
      : sim_(std::move(sim)), name_(name), active_(active) {}
  ~SimDevice() override { this->Shutdown(); }

  DeviceHealth Health() const override {
    DeviceHealth h;
    h.name = name_;
    h.driver = "sim";
    h.state = this->state();
    AddCounters(&h);
    return h;
  }

 protected:
  virtual void AddCounters(DeviceHealth*) const {}
  absl::Status OnConfigure() override { return sim_->Configure(); }
  absl::Status OnActivate(SteadyTime now) override {
    Simulator::DeviceState& d = sim_->devices();
    {
      absl::MutexLock lock(&d.start_mu);
      if (!d.start_requested.has_value()) d.start_requested = now;
    }
    active_->store(true);
    return absl::OkStatus();
  }
  absl::Status OnDeactivate() override {
    active_->store(false);
    return absl::OkStatus();
  }
  void OnShutdown() override { active_->store(false); }

  std::shared_ptr<Simulator> sim_;
  const char* name_;
  std::atomic<bool>* active_;
};

class SimLaser final : public SimDevice<LaserScannerInterface> {
 public:
  explicit SimLaser(std::shared_ptr<Simulator> sim)
      : SimDevice(sim, "laser", &sim->devices().laser_active) {}
  LaserSpec spec() const override {
    const sim::LaserSimOptions& o = sim_->options().laser;
    LaserSpec spec;
    spec.beams = static_cast<int>(std::lround(180.0 / o.angular_resolution_deg)) + 1;
    spec.angle_min_rad = -M_PI / 2.0;
    spec.angle_increment_rad = o.angular_resolution_deg * kDegToRad;
    spec.max_range_m = o.max_range_m;
    spec.scan_rate_hz = o.scan_rate_hz;
    return spec;
  }
  SensorStreamInterface* stream() override { return sim_.get(); }

 protected:
  void AddCounters(DeviceHealth* h) const override {
    h->counters = {{"scans", sim_->devices().scans.load()}};
  }
};

class SimBase final : public SimDevice<MobileBaseInterface> {
 public:
  explicit SimBase(std::shared_ptr<Simulator> sim)
      : SimDevice(sim, "base", &sim->devices().base_active) {}
  BaseLimits limits() const override {
    BaseLimits l;
    l.drivable = true;
    l.max_speed_mps = sim_->options().robot.max_speed_mps;
    l.max_angular_speed_radps = sim_->options().robot.max_angular_speed_radps;
    l.command_timeout = std::chrono::milliseconds(sim_->options().command_timeout_ms);
    return l;
  }
  SensorStreamInterface* stream() override { return sim_.get(); }
  absl::Status SetVelocity(const VelocityCommand& command, SteadyTime now) override {
    if (!active()) {
      return absl::FailedPreconditionError(absl::StrCat("base is ", LifecycleStateName(state()),
                                                        ": velocity commands need it active"));
    }
    if (!std::isfinite(command.v_mps)) return absl::InvalidArgumentError("v_mps: not finite");
    if (!std::isfinite(command.omega_radps)) {
      return absl::InvalidArgumentError("omega_radps: not finite");
    }
    const BaseLimits l = limits();
    const VelocityCommand clamped{
        std::clamp(command.v_mps, -l.max_speed_mps, l.max_speed_mps),
        std::clamp(command.omega_radps, -l.max_angular_speed_radps, l.max_angular_speed_radps)};
    Simulator::DeviceState& d = sim_->devices();
    absl::MutexLock lock(&d.base_mu);
    d.commanded = clamped;
    d.watchdog.Commanded(now, clamped.v_mps != 0.0 || clamped.omega_radps != 0.0);
    d.fresh_command = true;
    ++d.commands;
    return absl::OkStatus();
  }
  absl::Status Stop() override {
    Simulator::DeviceState& d = sim_->devices();
    absl::MutexLock lock(&d.base_mu);
    d.commanded = {};
    d.watchdog.Disarm();
    d.fresh_command = true;  // a stop is a command too (lockstep)
    return absl::OkStatus();
  }
  VelocityCommand commanded() const override {
    Simulator::DeviceState& d = sim_->devices();
    absl::MutexLock lock(&d.base_mu);
    return d.commanded;
  }

 protected:
  absl::Status OnDeactivate() override {
    (void)Stop();
    return SimDevice::OnDeactivate();
  }
  void AddCounters(DeviceHealth* h) const override {
    Simulator::DeviceState& d = sim_->devices();
    absl::MutexLock lock(&d.base_mu);
    h->counters = {{"commands", d.commands},
                   {"watchdog_stops", d.watchdog.fired()},
                   {"collision_steps", d.collisions.load()}};
  }
};

class SimPtz final : public SimDevice<PanTiltZoomInterface> {
 public:
  explicit SimPtz(std::shared_ptr<Simulator> sim)
      : SimDevice(sim, "ptz", &sim->devices().ptz_active) {}
  PtzLimits limits() const override { return sim_->devices().limits; }
  absl::Status MoveTo(const PtzPose& target) override {
    if (!active()) {
      return absl::FailedPreconditionError(
          absl::StrCat("ptz is ", LifecycleStateName(state()), ": moves need it active"));
    }
    if (absl::Status s = CheckPtzTarget(target, limits()); !s.ok()) return s;
    Simulator::DeviceState& d = sim_->devices();
    absl::MutexLock lock(&d.ptz_mu);
    d.ptz_target = target;
    ++d.ptz_moves;
    return absl::OkStatus();
  }
  PtzState Current() const override {
    Simulator::DeviceState& d = sim_->devices();
    absl::MutexLock lock(&d.ptz_mu);
    return {d.ptz_pose, d.ptz_target, !SamePose(d.ptz_pose, d.ptz_target)};
  }

 protected:
  void AddCounters(DeviceHealth* h) const override {
    Simulator::DeviceState& d = sim_->devices();
    absl::MutexLock lock(&d.ptz_mu);
    h->counters = {{"moves", d.ptz_moves}};
  }
};

class SimCamera final : public SimDevice<CameraInterface> {
 public:
  explicit SimCamera(std::shared_ptr<Simulator> sim)
      : SimDevice(sim, "camera", &sim->devices().camera_active) {}
  CameraSpec spec() const override {
    const SimCameraOptions& o = sim_->options().camera;
    return {o.width_px, o.height_px, o.horizontal_fov_deg * kDegToRad, o.frame_rate_hz};
  }
  // Renders the newest frame on the caller's thread the first time it is
  // asked for (about 40 ms at 640x480); later calls for the same frame
  // share the image.
  std::shared_ptr<const CameraFrame> LatestFrame() const override {
    if (!active()) return nullptr;
    const std::shared_ptr<const Simulator::DeviceState::FrameState> state =
        sim_->devices().frame_state.load();
    if (state == nullptr) return nullptr;
    absl::MutexLock lock(&render_mu_);
    if (rendered_ != nullptr && rendered_->sequence == state->frame->sequence) return rendered_;
    auto frame = std::make_shared<CameraFrame>(*state->frame);
    const SimulatorOptions& o = sim_->options();
    frame->bgr = sim_->renderer().Render(sim_->CameraViewAt(state->robot, frame->ptz.pose));
    sim::ApplyCameraEffects(state->blurred ? o.camera.blur_sigma_px : 0.0, o.camera.noise_sigma,
                            DeriveSeed(o.seed, 1000 + frame->sequence), &frame->bgr);
    rendered_ = std::move(frame);
    ++renders_;
    return rendered_;
  }

 protected:
  absl::Status OnDeactivate() override {
    sim_->devices().frame_state.store(nullptr);
    absl::MutexLock lock(&render_mu_);
    rendered_ = nullptr;
    return SimDevice::OnDeactivate();
  }
  void AddCounters(DeviceHealth* h) const override {
    absl::MutexLock lock(&render_mu_);
    h->counters = {{"frames", sim_->devices().frames.load()}, {"rendered", renders_}};
  }

 private:
  // Only clients of the camera take this lock (never the intake loop).
  mutable absl::Mutex render_mu_;
  mutable std::shared_ptr<const CameraFrame> rendered_ ABSL_GUARDED_BY(render_mu_);
  mutable uint64_t renders_ ABSL_GUARDED_BY(render_mu_) = 0;
};

}  // namespace

DeviceSet CreateSimulatorDevices(const SimulatorOptions& options,
                                 std::shared_ptr<Simulator>* simulator) {
  auto sim = std::make_shared<Simulator>(options);
  DeviceSet set;
  set.kind = "sim";
  set.description = options.floor_plan_path.empty() ? "the built-in flat" : options.floor_plan_path;
  set.laser = std::make_unique<SimLaser>(sim);
  set.base = std::make_unique<SimBase>(sim);
  set.ptz = std::make_unique<SimPtz>(sim);
  set.camera = std::make_unique<SimCamera>(sim);
  if (simulator != nullptr) *simulator = sim;
  return set;
}

}  // namespace seekmap::drivers
