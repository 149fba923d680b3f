#include "drivers/sim/simulator_source.h"

#include <cmath>
#include <limits>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace seekmap::drivers {
namespace {

using sensors::LaserScan;
using sensors::OdometryReading;
using sensors::Pose2;
using sensors::SensorMessage;
using sensors::SourceState;

constexpr double kMaxSpeed = 1000.0;
constexpr double kMaxTimeStepS = 0.1;
// Slack of the due test, so that a message exactly at its due time is not
// held back by rounding.
constexpr double kPacingSlackS = 1e-9;

// SplitMix64 (Steele et al., OOPSLA 2014): independent seeds for the noise
// streams from one user seed.
uint64_t DeriveSeed(uint64_t seed, uint64_t stream) {
  uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

absl::Status InRange(double value, double lo, double hi, bool lo_open, const char* field) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (!ok) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " must be in ", lo_open ? "(" : "[", lo, ", ", hi, "], got ", value));
  }
  return absl::OkStatus();
}

absl::Status ValidateOptions(const SimulatorOptions& o) {
  if (auto s = InRange(o.speed, 0.0, kMaxSpeed, false, "speed"); !s.ok()) return s;
  if (auto s = InRange(o.time_step_s, 0.0, kMaxTimeStepS, true, "time_step_s"); !s.ok()) return s;
  const double max_rate = 1.0 / o.time_step_s;
  if (auto s = InRange(o.odometry_rate_hz, 0.0, max_rate, true, "odometry_rate_hz"); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(s.message(), " (at most 1 / time_step_s)"));
  }
  if (auto s = InRange(o.max_duration_s, 0.0, 1e7, true, "max_duration_s"); !s.ok()) return s;
  if (!o.floor_plan_path.empty()) {
    if (auto s = InRange(o.floor_plan_resolution_m, 0.0, 10.0, true, "floor_plan_resolution_m");
        !s.ok()) {
      return s;
    }
  }
  if (auto s = o.robot.Validate(); !s.ok()) return s;
  if (auto s = o.laser.Validate(); !s.ok()) return s;
  if (o.laser.scan_rate_hz > max_rate) {
    return absl::InvalidArgumentError(absl::StrCat("laser.scan_rate_hz must be at most ", max_rate,
                                                   " (1 / time_step_s), got ",
                                                   o.laser.scan_rate_hz));
  }
  sim::ExplorerOptions explorer = o.explorer;
  explorer.robot_radius_m = o.robot.radius_m;
  if (auto s = explorer.Validate(); !s.ok()) return s;
  if (explorer.view_range_m > o.laser.max_range_m) {
    return absl::InvalidArgumentError(
        absl::StrCat("explorer.view_range_m must not exceed laser.max_range_m (",
                     o.laser.max_range_m, "), got ", explorer.view_range_m));
  }
  if (o.start_pose.has_value()) {
    const Pose2& p = *o.start_pose;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta)) {
      return absl::InvalidArgumentError("start_pose must be finite");
    }
  }
  return absl::OkStatus();
}

int64_t StepsPer(double rate_hz, double time_step_s) {
  return std::max<int64_t>(1, std::llround(1.0 / (rate_hz * time_step_s)));
}

}  // namespace

absl::StatusOr<std::unique_ptr<SimulatorSource>> SimulatorSource::Create(
    const SimulatorOptions& options) {
  if (auto s = ValidateOptions(options); !s.ok()) return s;
  std::unique_ptr<sim::World> world;
  if (options.floor_plan_path.empty()) {
    world = std::make_unique<sim::World>(sim::World::BuiltInFlat());
  } else {
    absl::StatusOr<sim::World> loaded =
        sim::World::FromImage(options.floor_plan_path, options.floor_plan_resolution_m);
    if (!loaded.ok()) return loaded.status();
    world = std::make_unique<sim::World>(*std::move(loaded));
  }
  Pose2 start;
  if (options.start_pose.has_value()) {
    start = *options.start_pose;
    const double clearance = world->ClearanceAtM(start.x, start.y);
    if (clearance < options.robot.radius_m) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "start_pose (%.3f, %.3f) is not free in %s: clearance %.3f m < robot.radius_m %.3f m",
          start.x, start.y, world->name(), clearance, options.robot.radius_m));
    }
  } else {
    const std::optional<Pose2> found = sim::Explorer::DefaultStartPose(
        *world, options.robot.radius_m + options.explorer.safety_margin_m);
    if (!found.has_value()) {
      return absl::FailedPreconditionError(
          absl::StrFormat("%s has no free space for a robot of robot.radius_m %.3f m (+ "
                          "explorer.safety_margin_m %.3f m)",
                          world->name(), options.robot.radius_m, options.explorer.safety_margin_m));
    }
    start = *found;
  }
  return std::unique_ptr<SimulatorSource>(new SimulatorSource(options, std::move(world), start));
}

SimulatorSource::SimulatorSource(const SimulatorOptions& options, std::unique_ptr<sim::World> world,
                                 const Pose2& start)
    : options_(options),
      world_(std::move(world)),
      steps_per_odometry_(StepsPer(options.odometry_rate_hz, options.time_step_s)),
      steps_per_scan_(StepsPer(options.laser.scan_rate_hz, options.time_step_s)) {
  robot_ = std::make_unique<sim::SimRobot>(world_.get(), options.robot, start,
                                           DeriveSeed(options.seed, 0));
  laser_ =
      std::make_unique<sim::LaserSim>(world_.get(), options.laser, DeriveSeed(options.seed, 1));
  sim::ExplorerOptions explorer = options.explorer;
  explorer.robot_radius_m = options.robot.radius_m;
  explorer_ = std::make_unique<sim::Explorer>(world_.get(), explorer, start);
}

void SimulatorSource::Start(std::chrono::steady_clock::time_point now) {
  if (state_ != SourceState::kIdle) return;
  start_ = now;
  state_ = SourceState::kRunning;
  EmitDue();  // t = 0
}

void SimulatorSource::EmitDue() {
  const double t = sim_time_s();
  const std::string text = absl::StrFormat("%.6f", t);
  const Pose2& odometry = robot_->odometry_pose();
  if (steps_ % steps_per_odometry_ == 0) {
    OdometryReading reading;
    reading.timestamp_s = t;
    reading.timestamp_text = text;
    reading.pose = odometry;
    reading.tv_mps = robot_->v_mps();
    reading.rv_radps = robot_->omega_radps();
    pending_.push_back({t, std::move(reading), std::nullopt});
  }
  if (steps_ % steps_per_scan_ == 0) {
    const Pose2 true_laser = sim::Compose(robot_->true_pose(), laser_->mount());
    LaserScan scan;
    laser_->Scan(true_laser, &scan);
    explorer_->Observe(true_laser, scan);
    scan.timestamp_s = t;
    scan.timestamp_text = text;
    scan.has_poses = true;
    scan.robot_pose = odometry;
    scan.laser_pose = sim::Compose(odometry, laser_->mount());
    pending_.push_back(
        {t, std::move(scan), SimulatedScanTruth{t, robot_->true_pose(), true_laser}});
  }
}

void SimulatorSource::Advance() {
  const sim::Explorer::Command command =
      explorer_->Update(robot_->true_pose(), sim_time_s(), robot_->collided());
  robot_->SetCommand(command.v_mps, command.omega_radps);
  robot_->Step(options_.time_step_s);
  ++steps_;
  EmitDue();
  if (explorer_->finished() || sim_time_s() >= options_.max_duration_s) sim_done_ = true;
}

void SimulatorSource::Poll(std::chrono::steady_clock::time_point now, size_t max_messages,
                           std::vector<SensorMessage>* out) {
  if (state_ != SourceState::kRunning) return;
  const double target_s =
      options_.speed > 0.0
          ? options_.speed * std::chrono::duration<double>(now - start_).count() + kPacingSlackS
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
    if (sim_done_) break;
    if ((steps_ + 1) * options_.time_step_s > target_s) break;
    Advance();
  }
  if (sim_done_ && pending_.empty()) state_ = SourceState::kFinished;
}

sensors::SourceProgress SimulatorSource::Progress() const {
  sensors::SourceProgress p;
  p.kind = "sim";
  p.description =
      absl::StrFormat("%s (%.1f x %.1f m)", world_->name(), world_->width_m(), world_->height_m());
  p.state = state_;
  p.fraction = explorer_->coverage();
  p.messages = messages_;
  p.laser_scans = laser_scans_;
  p.odometry_readings = odometry_readings_;
  p.speed = options_.speed;
  p.log_time_s = last_emitted_s_;
  return p;
}

std::optional<SimulatedScanTruth> SimulatorSource::last_scan_truth() const {
  if (scan_truth_.empty()) return std::nullopt;
  return scan_truth_.back();
}

}  // namespace seekmap::drivers
