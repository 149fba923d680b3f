#include "drivers/sim/simulator.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "absl/status/status.h"
#include "drivers/sim/coverage_tour.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/imgproc.hpp"

namespace seekmap::drivers {
namespace {

using sensors::LaserScan;
using sensors::OdometryReading;
using sensors::SensorMessage;
using std::chrono::milliseconds;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

// An arbitrary start time; tests pass time points, they never sleep.
const Clock::time_point kStart = Clock::time_point() + std::chrono::hours(1);

double Timestamp(const SensorMessage& message) {
  return std::visit([](const auto& m) { return m.timestamp_s; }, message);
}

// The simulator's devices, configured, optionally driven by the coverage
// tour (which then runs one control step before every read, as the
// runtime's task loop would).
struct SimRig {
  std::shared_ptr<Simulator> sim;
  DeviceSet devices;
  std::unique_ptr<sim::CoverageTour> tour;

  void Activate(Clock::time_point now) {
    for (DeviceInterface* d : devices.Devices()) ASSERT_TRUE(d->Activate(now).ok());
  }
  void Read(Clock::time_point now, size_t max, std::vector<SensorMessage>* out) {
    if (tour) tour->Cycle(now);
    sim->Read(now, max, out);
  }
};

std::unique_ptr<SimRig> MakeRig(const SimulatorOptions& options, bool tour) {
  auto rig = std::make_unique<SimRig>();
  rig->devices = CreateSimulatorDevices(options, &rig->sim);
  for (DeviceInterface* d : rig->devices.Devices()) {
    const absl::Status configured = d->Configure();
    EXPECT_TRUE(configured.ok()) << configured;
    if (!configured.ok()) return nullptr;
  }
  if (tour) {
    rig->tour =
        std::make_unique<sim::CoverageTour>(rig->sim, rig->devices.base.get(), options.explorer);
  }
  return rig;
}

std::string ConfigureError(const SimulatorOptions& options) {
  Simulator sim(options);
  const absl::Status s = sim.Configure();
  EXPECT_FALSE(s.ok());
  return std::string(s.message());
}

TEST(SimulatorTest, ValidationNamesTheField) {
  SimulatorOptions o;
  o.speed = -1.0;
  EXPECT_THAT(ConfigureError(o), HasSubstr("speed"));
  o = SimulatorOptions();
  o.speed = std::nan("");
  EXPECT_THAT(ConfigureError(o), HasSubstr("speed"));
  o = SimulatorOptions();
  o.time_step_s = 0.0;
  EXPECT_THAT(ConfigureError(o), HasSubstr("time_step_s"));
  o = SimulatorOptions();
  o.odometry_rate_hz = 500.0;
  EXPECT_THAT(ConfigureError(o), HasSubstr("odometry_rate_hz"));
  o = SimulatorOptions();
  o.driver_period_s = 0.001;
  EXPECT_THAT(ConfigureError(o), HasSubstr("driver_period_s"));
  o = SimulatorOptions();
  o.laser.angular_resolution_deg = 2.0;
  EXPECT_THAT(ConfigureError(o), HasSubstr("laser.angular_resolution_deg"));
  o = SimulatorOptions();
  o.robot.max_speed_mps = -0.5;
  EXPECT_THAT(ConfigureError(o), HasSubstr("robot.max_speed_mps"));
  o = SimulatorOptions();
  o.explorer.view_range_m = 9.0;
  EXPECT_THAT(ConfigureError(o), HasSubstr("explorer.view_range_m"));
  o = SimulatorOptions();
  o.ptz.max_zoom = 0.5;
  EXPECT_THAT(ConfigureError(o), HasSubstr("ptz.min_zoom"));
  o = SimulatorOptions();
  o.camera.frame_rate_hz = 0.0;
  EXPECT_THAT(ConfigureError(o), HasSubstr("camera.frame_rate_hz"));
  o = SimulatorOptions();
  o.start_pose = sensors::Pose2{0.02, 4.0, 0.0};  // in the outer wall
  EXPECT_THAT(ConfigureError(o), HasSubstr("start_pose"));
  o = SimulatorOptions();
  o.floor_plan_path = "/nonexistent/plan.png";
  Simulator missing(o);
  const absl::Status s = missing.Configure();
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(s.message()), HasSubstr("/nonexistent/plan.png"));
  EXPECT_EQ(missing.Configure(), s) << "a second Configure repeats the first result";
  o.floor_plan_resolution_m = 0.0;
  EXPECT_THAT(ConfigureError(o), HasSubstr("floor_plan_resolution_m"));
  o = SimulatorOptions();
  o.camera.focus_time_s = -1.0;
  EXPECT_THAT(ConfigureError(o), HasSubstr("camera.focus_time_s"));
  o = SimulatorOptions();
  o.scene.objects.push_back({"cup", 1.7, 2.0});
  EXPECT_THAT(ConfigureError(o), HasSubstr("scene.objects[0]: objects need scene.photos_dir"));
  o.scene.objects[0].name = "../cup";
  EXPECT_THAT(ConfigureError(o), HasSubstr("scene.objects[0].name"));
  o = SimulatorOptions();
  o.scene.photos_dir = "/nonexistent/objects";
  EXPECT_THAT(ConfigureError(o), HasSubstr("/nonexistent/objects/ko8_single/negative"));
}

std::string ObjectsDir() {
  const char* env = std::getenv("SEEKMAP_DATA");
  return std::string(env != nullptr && env[0] != '\0' ? env : SEEKMAP_DATA_DEFAULT) + "/objects";
}

// Reads until the camera has a frame newer than `after`.
std::shared_ptr<const CameraFrame> NextFrame(SimRig& rig, Clock::time_point* now, uint64_t after) {
  std::vector<SensorMessage> out;
  for (int i = 0; i < 1000; ++i) {
    *now += milliseconds(10);
    rig.Read(*now, 1000, &out);
    auto frame = rig.devices.camera->LatestFrame();
    if (frame != nullptr && frame->sequence > after) return frame;
  }
  return nullptr;
}

// Sharpness: the mean absolute difference of horizontal neighbours.
double Sharpness(const cv::Mat& bgr) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Mat diff;
  cv::absdiff(grey.colRange(1, grey.cols), grey.colRange(0, grey.cols - 1), diff);
  return cv::mean(diff)[0];
}

TEST(SimulatorCameraTest, ShowsThePhotographedCupOnTheTableAndBlursWhileMoving) {
  if (!std::filesystem::exists(ObjectsDir() + "/ko8_views")) {
    GTEST_SKIP() << "\n\n*** SKIPPED: KO8 photographs not found under " << ObjectsDir()
                 << " (set SEEKMAP_DATA) ***\n";
  }
  SimulatorOptions o;
  o.speed = 1.0;
  o.scene.photos_dir = ObjectsDir();
  o.scene.objects.push_back({"cup", 1.7, 2.0});  // on the kitchen table (0.75 m)
  // In the kitchen, 1.5 m east of the cup, facing it.
  o.start_pose = sensors::Pose2{3.2, 2.0, M_PI};
  o.camera.noise_sigma = 0.0;
  auto rig = MakeRig(o, false);
  ASSERT_NE(rig, nullptr);
  const sim::PlacedObject& cup = rig->sim->renderer().objects().at(0);
  EXPECT_NEAR(cup.z_m, 0.75, 1e-9) << "stands on the table";
  Clock::time_point now = kStart;
  rig->Activate(now);
  // Tilt down onto the cup: 1.5 m away, 0.3 m below the camera.
  const double tilt = -std::atan2(1.1 - 0.8, 1.5);
  ASSERT_TRUE(rig->devices.ptz->MoveTo({0.0, tilt, 4.0}).ok());
  auto first = NextFrame(*rig, &now, 0);  // t = 0: taken before the move began
  ASSERT_NE(first, nullptr);
  auto moving = NextFrame(*rig, &now, first->sequence);
  ASSERT_NE(moving, nullptr);
  EXPECT_TRUE(moving->ptz.moving);
  // Wait until the move has settled and the focus time has passed.
  std::shared_ptr<const CameraFrame> sharp;
  uint64_t last = moving->sequence;
  for (int i = 0; i < 100 && sharp == nullptr; ++i) {
    auto f = NextFrame(*rig, &now, last);
    ASSERT_NE(f, nullptr);
    last = f->sequence;
    if (!f->ptz.moving && f->timestamp_s > moving->timestamp_s + 3.0) sharp = f;
  }
  ASSERT_NE(sharp, nullptr);
  EXPECT_NEAR(sharp->ptz.pose.zoom, 4.0, 1e-9);
  // The cup fills the middle of the zoomed image.
  cv::Mat ids;
  rig->sim->renderer().Render(rig->sim->CameraViewAt(rig->sim->Truth().robot_pose, sharp->ptz.pose),
                              &ids);
  const cv::Rect box = cv::boundingRect(ids == 1);
  EXPECT_GT(box.width, 60);
  EXPECT_NEAR(box.x + box.width / 2.0, 320.0, 40.0);
  EXPECT_NEAR(box.y + box.height / 2.0, 240.0, 80.0);
  // The image is the render of the truth (no noise here), not a blank.
  const cv::Mat truth = rig->sim->renderer().Render(
      rig->sim->CameraViewAt(rig->sim->Truth().robot_pose, sharp->ptz.pose));
  EXPECT_EQ(cv::norm(truth, sharp->bgr, cv::NORM_INF), 0.0);
  // Out of focus while moving: blurred against the render of its pose.
  const cv::Mat moving_truth = rig->sim->renderer().Render(
      rig->sim->CameraViewAt(rig->sim->Truth().robot_pose, moving->ptz.pose));
  EXPECT_LT(Sharpness(moving->bgr), 0.7 * Sharpness(moving_truth));
  EXPECT_EQ(rig->devices.camera->LatestFrame(), rig->devices.camera->LatestFrame())
      << "one render per frame";
}

TEST(SimulatorTest, PacesAtSpeedOne) {
  std::unique_ptr<SimRig> rig = MakeRig(SimulatorOptions(), /*tour=*/false);
  ASSERT_NE(rig, nullptr);
  EXPECT_EQ(rig->devices.kind, "sim");
  std::vector<SensorMessage> out;
  rig->Read(kStart, 100, &out);  // before activation: nothing
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(rig->sim->status().state, StreamState::kIdle);
  rig->Activate(kStart);
  rig->Read(kStart, 100, &out);
  // t = 0: one odometry reading and one scan.
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(std::holds_alternative<OdometryReading>(out[0]));
  EXPECT_TRUE(std::holds_alternative<LaserScan>(out[1]));
  EXPECT_EQ(std::get<OdometryReading>(out[0]).timestamp_text, "0.000000");
  out.clear();
  rig->Read(kStart + milliseconds(1000), 1000, &out);
  // (0, 1] s: 20 odometry readings at 20 Hz, 5 scans at 5 Hz.
  int odometry = 0;
  int scans = 0;
  for (const SensorMessage& m : out) {
    EXPECT_GT(Timestamp(m), 0.0);
    EXPECT_LE(Timestamp(m), 1.0 + 1e-9);
    (std::holds_alternative<LaserScan>(m) ? scans : odometry)++;
  }
  EXPECT_EQ(odometry, 20);
  EXPECT_EQ(scans, 5);
  EXPECT_EQ(std::visit([](const auto& m) { return m.timestamp_text; }, out.back()), "1.000000");
  out.clear();
  rig->Read(kStart + milliseconds(1000), 1000, &out);
  EXPECT_TRUE(out.empty());
  // max_messages bounds a Read; the rest follows in the next one.
  rig->Read(kStart + milliseconds(2000), 10, &out);
  EXPECT_EQ(out.size(), 10u);
  rig->Read(kStart + milliseconds(2000), 1000, &out);
  EXPECT_EQ(out.size(), 25u);
  const StreamStatus p = rig->sim->status();
  EXPECT_THAT(p.description, HasSubstr("built-in flat"));
  EXPECT_EQ(p.state, StreamState::kRunning);
  EXPECT_EQ(p.messages, 52u);
  EXPECT_EQ(p.laser_scans, 11u);
  EXPECT_EQ(p.odometry_readings, 41u);
  EXPECT_NEAR(p.time_s, 2.0, 1e-9);
  EXPECT_EQ(p.fraction, 0.0);  // no driver reports coverage
  EXPECT_EQ(rig->sim->scan_truth().size(), 11u);
}

TEST(SimulatorTest, SpeedTwoRunsTwiceAsFast) {
  SimulatorOptions options;
  options.speed = 2.0;
  std::unique_ptr<SimRig> rig = MakeRig(options, /*tour=*/false);
  rig->Activate(kStart);
  std::vector<SensorMessage> out;
  rig->Read(kStart + milliseconds(500), 1000, &out);
  ASSERT_FALSE(out.empty());
  EXPECT_NEAR(Timestamp(out.back()), 1.0, 1e-9);
  EXPECT_EQ(out.size(), 2u + 25u);
}

TEST(SimulatorTest, SpeedZeroIsBoundedByMaxMessages) {
  SimulatorOptions options;
  options.speed = 0.0;
  std::unique_ptr<SimRig> rig = MakeRig(options, /*tour=*/false);
  rig->Activate(kStart);
  std::vector<SensorMessage> out;
  rig->Read(kStart, 7, &out);
  EXPECT_EQ(out.size(), 7u);
  rig->Read(kStart, 7, &out);
  EXPECT_EQ(out.size(), 14u);
  rig->Read(kStart, 0, &out);
  EXPECT_EQ(out.size(), 14u);
  for (size_t i = 1; i < out.size(); ++i) EXPECT_LE(Timestamp(out[i - 1]), Timestamp(out[i]));
}

TEST(SimulatorTest, AnAttachedDriverSteersInLockstepOnePeriodPerCommand) {
  SimulatorOptions options;
  options.speed = 0.0;
  options.driver_period_s = 0.5;
  std::unique_ptr<SimRig> rig = MakeRig(options, /*tour=*/false);
  rig->sim->AttachDriver();
  rig->Activate(kStart);
  std::vector<SensorMessage> out;
  rig->sim->Read(kStart, 1000, &out);
  // t = 0 is emitted; the first period waits for the driver's command.
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(rig->sim->Truth().periods_reached, 1u);
  out.clear();
  ASSERT_TRUE(rig->devices.base->SetVelocity({0.2, 0.0}, kStart).ok());
  rig->sim->Read(kStart, 1000, &out);
  ASSERT_FALSE(out.empty());
  EXPECT_NEAR(Timestamp(out.back()), 0.5, 1e-9) << "one period per command";
  EXPECT_EQ(rig->sim->Truth().periods_reached, 2u);
  EXPECT_NEAR(rig->sim->Truth().time_s, 0.5, 1e-9);
  out.clear();
  // However late in wall time: no command, no progress, and no watchdog.
  rig->sim->Read(kStart + std::chrono::seconds(10), 1000, &out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(rig->devices.base->commanded().v_mps, 0.2);
  ASSERT_TRUE(rig->devices.base->SetVelocity({0.2, 0.0}, kStart + std::chrono::seconds(10)).ok());
  rig->sim->Read(kStart + std::chrono::seconds(10), 1000, &out);
  EXPECT_NEAR(Timestamp(out.back()), 1.0, 1e-9);
  // The robot moved 0.2 m/s for about 1 s (it accelerates first).
  EXPECT_GT(rig->sim->Truth().robot_pose.x - rig->sim->start_pose().x, 0.1);
}

TEST(SimulatorTest, WithoutADriverTheWatchdogStopsTheBase) {
  SimulatorOptions options;
  options.speed = 0.0;
  std::unique_ptr<SimRig> rig = MakeRig(options, /*tour=*/false);
  rig->Activate(kStart);
  std::vector<SensorMessage> out;
  ASSERT_TRUE(rig->devices.base->SetVelocity({0.2, 0.0}, kStart).ok());
  rig->sim->Read(kStart + milliseconds(100), 1000, &out);
  EXPECT_EQ(out.size(), 1000u) << "no lockstep without a driver";
  EXPECT_EQ(rig->devices.base->commanded().v_mps, 0.2);
  rig->sim->Read(kStart + milliseconds(700), 10, &out);
  EXPECT_EQ(rig->devices.base->commanded().v_mps, 0.0);
}

// The same tour twice, read in different batches and at different wall
// times: the lockstep makes it repeat exactly.
TEST(SimulatorTest, TheTourRepeatsWhateverTheReadsTiming) {
  SimulatorOptions options;
  options.speed = 0.0;
  std::unique_ptr<SimRig> a = MakeRig(options, /*tour=*/true);
  std::unique_ptr<SimRig> b = MakeRig(options, /*tour=*/true);
  a->Activate(kStart);
  b->Activate(kStart);
  std::vector<SensorMessage> ma, mb;
  for (int i = 0; ma.size() < 3000 && i < 100000; ++i) a->Read(kStart, 7, &ma);
  Clock::time_point t = kStart;
  for (int i = 0; mb.size() < 3000 && i < 100000; ++i) {
    t += milliseconds(i % 3 == 0 ? 900 : 1);  // sometimes later than the watchdog
    b->Read(t, 500, &mb);
  }
  ASSERT_GE(ma.size(), 3000u);
  ASSERT_GE(mb.size(), 3000u);
  for (size_t i = 0; i < 3000; ++i) {
    ASSERT_EQ(Timestamp(ma[i]), Timestamp(mb[i])) << i;
    if (const auto* s = std::get_if<LaserScan>(&ma[i])) {
      ASSERT_EQ(s->robot_pose.x, std::get<LaserScan>(mb[i]).robot_pose.x) << i;
    }
  }
}

TEST(SimulatorTest, ScansCarryOdometryPosesAndTruthIsKept) {
  SimulatorOptions options;
  options.speed = 0.0;
  std::unique_ptr<SimRig> rig = MakeRig(options, /*tour=*/true);
  rig->Activate(kStart);
  std::vector<SensorMessage> out;
  while (out.size() < 2000) rig->Read(kStart, 2000 - out.size(), &out);
  const OdometryReading* last_odometry = nullptr;
  size_t scans = 0;
  double max_speed = 0.0;
  for (const SensorMessage& m : out) {
    if (const auto* o = std::get_if<OdometryReading>(&m)) {
      last_odometry = o;
      max_speed = std::max(max_speed, std::abs(o->tv_mps));
      EXPECT_LE(std::abs(o->rv_radps), 1.0 + 1e-9);
      continue;
    }
    const LaserScan& scan = std::get<LaserScan>(m);
    ASSERT_NE(last_odometry, nullptr);
    // Scans and odometry share time steps (5 Hz divides 20 Hz).
    EXPECT_EQ(scan.timestamp_s, last_odometry->timestamp_s);
    EXPECT_TRUE(scan.has_poses);
    EXPECT_EQ(scan.robot_pose.x, last_odometry->pose.x);
    EXPECT_EQ(scan.robot_pose.theta, last_odometry->pose.theta);
    const sensors::Pose2 laser = sim::Compose(scan.robot_pose, {0.1, 0.0, 0.0});
    EXPECT_NEAR(scan.laser_pose.x, laser.x, 1e-12);
    EXPECT_NEAR(scan.laser_pose.y, laser.y, 1e-12);
    EXPECT_EQ(scan.ranges_m.size(), 181u);
    EXPECT_DOUBLE_EQ(scan.max_range_m, 8.0);
    for (float r : scan.ranges_m) {
      EXPECT_GE(r, 0.0f);
      EXPECT_LE(r, 8.0f);
    }
    const SimulatedScanTruth& truth = rig->sim->scan_truth()[scans];
    EXPECT_EQ(truth.timestamp_s, scan.timestamp_s);
    ++scans;
  }
  EXPECT_EQ(scans, rig->sim->scan_truth().size());
  EXPECT_GT(max_speed, 0.3);
  EXPECT_LE(max_speed, 0.5 + 1e-9);
  // Odometry drifts away from the truth, but not wildly in 80 s.
  const SimulatedScanTruth truth = *rig->sim->last_scan_truth();
  const LaserScan& last_scan = [&]() -> const LaserScan& {
    for (auto it = out.rbegin(); it != out.rend(); ++it) {
      if (const auto* s = std::get_if<LaserScan>(&*it)) return *s;
    }
    return std::get<LaserScan>(out.front());
  }();
  const double error = std::hypot(last_scan.robot_pose.x - truth.robot_pose.x,
                                  last_scan.robot_pose.y - truth.robot_pose.y);
  EXPECT_GT(error, 0.0);
  EXPECT_LT(error, 1.0);
}

TEST(SimulatorTest, SameSeedSameMessages) {
  SimulatorOptions options;
  options.speed = 0.0;
  std::unique_ptr<SimRig> a = MakeRig(options, true);
  std::unique_ptr<SimRig> b = MakeRig(options, true);
  options.seed = 2;
  std::unique_ptr<SimRig> c = MakeRig(options, true);
  std::vector<SensorMessage> ma, mb, mc;
  for (SimRig* r : {a.get(), b.get(), c.get()}) r->Activate(kStart);
  while (ma.size() < 500) a->Read(kStart, 500 - ma.size(), &ma);
  while (mb.size() < 500) b->Read(kStart, 500 - mb.size(), &mb);
  while (mc.size() < 500) c->Read(kStart, 500 - mc.size(), &mc);
  bool differs = false;
  for (size_t i = 0; i < ma.size(); ++i) {
    if (const auto* s = std::get_if<LaserScan>(&ma[i])) {
      EXPECT_EQ(s->ranges_m, std::get<LaserScan>(mb[i]).ranges_m);
      EXPECT_EQ(s->robot_pose.x, std::get<LaserScan>(mb[i]).robot_pose.x);
      differs = differs || s->ranges_m != std::get<LaserScan>(mc[i]).ranges_m;
    }
  }
  EXPECT_TRUE(differs);
}

TEST(SimulatorTest, TheTourDrivesTheBuiltInFlatToTheEnd) {
  SimulatorOptions options;
  options.speed = 0.0;
  // The explorer decides at every physics step, as in the evaluation's tours.
  options.driver_period_s = options.time_step_s;
  std::unique_ptr<SimRig> rig = MakeRig(options, /*tour=*/true);
  rig->Activate(kStart);
  std::vector<SensorMessage> out;
  int reads = 0;
  while (rig->sim->status().state != StreamState::kFinished && reads < 200000) {
    out.clear();
    rig->Read(kStart, 256, &out);
    EXPECT_LE(out.size(), 256u);
    ++reads;
  }
  const StreamStatus p = rig->sim->status();
  EXPECT_EQ(p.state, StreamState::kFinished);
  EXPECT_GT(p.fraction, 0.95);
  EXPECT_LT(p.time_s, 1800.0);
  EXPECT_EQ(p.laser_scans, rig->sim->scan_truth().size());
  EXPECT_TRUE(rig->tour->finished());
  EXPECT_EQ(rig->devices.base->commanded().v_mps, 0.0);
  out.clear();
  rig->Read(kStart + std::chrono::hours(1), 256, &out);
  EXPECT_TRUE(out.empty());
  std::cout << "[sim] " << p.description << ": finished after " << p.time_s << " simulated s, "
            << p.laser_scans << " scans, " << p.odometry_readings << " odometry readings, coverage "
            << 100.0 * p.fraction << " %\n";
}

}  // namespace
}  // namespace seekmap::drivers
