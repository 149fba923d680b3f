#include "drivers/sim/simulator_source.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::drivers {
namespace {

using sensors::LaserScan;
using sensors::OdometryReading;
using sensors::SensorMessage;
using sensors::SourceProgress;
using sensors::SourceState;
using std::chrono::milliseconds;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

// An arbitrary start time; tests pass time points, they never sleep.
const Clock::time_point kStart = Clock::time_point() + std::chrono::hours(1);

double Timestamp(const SensorMessage& message) {
  return std::visit([](const auto& m) { return m.timestamp_s; }, message);
}

std::unique_ptr<SimulatorSource> MakeSource(const SimulatorOptions& options) {
  absl::StatusOr<std::unique_ptr<SimulatorSource>> source = SimulatorSource::Create(options);
  EXPECT_TRUE(source.ok()) << source.status();
  return source.ok() ? *std::move(source) : nullptr;
}

std::string CreateError(const SimulatorOptions& options) {
  absl::StatusOr<std::unique_ptr<SimulatorSource>> source = SimulatorSource::Create(options);
  EXPECT_FALSE(source.ok());
  return source.ok() ? "" : std::string(source.status().message());
}

TEST(SimulatorSourceTest, ValidationNamesTheField) {
  SimulatorOptions o;
  o.speed = -1.0;
  EXPECT_THAT(CreateError(o), HasSubstr("speed"));
  o = SimulatorOptions();
  o.speed = std::nan("");
  EXPECT_THAT(CreateError(o), HasSubstr("speed"));
  o = SimulatorOptions();
  o.time_step_s = 0.0;
  EXPECT_THAT(CreateError(o), HasSubstr("time_step_s"));
  o = SimulatorOptions();
  o.odometry_rate_hz = 500.0;
  EXPECT_THAT(CreateError(o), HasSubstr("odometry_rate_hz"));
  o = SimulatorOptions();
  o.laser.angular_resolution_deg = 2.0;
  EXPECT_THAT(CreateError(o), HasSubstr("laser.angular_resolution_deg"));
  o = SimulatorOptions();
  o.robot.max_speed_mps = -0.5;
  EXPECT_THAT(CreateError(o), HasSubstr("robot.max_speed_mps"));
  o = SimulatorOptions();
  o.explorer.view_range_m = 9.0;
  EXPECT_THAT(CreateError(o), HasSubstr("explorer.view_range_m"));
  o = SimulatorOptions();
  o.start_pose = sensors::Pose2{0.02, 4.0, 0.0};  // in the outer wall
  EXPECT_THAT(CreateError(o), HasSubstr("start_pose"));
  o = SimulatorOptions();
  o.floor_plan_path = "/nonexistent/plan.png";
  absl::StatusOr<std::unique_ptr<SimulatorSource>> missing = SimulatorSource::Create(o);
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(missing.status().message()), HasSubstr("/nonexistent/plan.png"));
  o.floor_plan_resolution_m = 0.0;
  EXPECT_THAT(CreateError(o), HasSubstr("floor_plan_resolution_m"));
}

TEST(SimulatorSourceTest, PacesAtSpeedOne) {
  std::unique_ptr<SimulatorSource> source = MakeSource(SimulatorOptions());
  ASSERT_NE(source, nullptr);
  std::vector<SensorMessage> out;
  source->Poll(kStart, 100, &out);  // before Start: nothing
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(source->Progress().state, SourceState::kIdle);
  source->Start(kStart);
  source->Poll(kStart, 100, &out);
  // t = 0: one odometry reading and one scan.
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(std::holds_alternative<OdometryReading>(out[0]));
  EXPECT_TRUE(std::holds_alternative<LaserScan>(out[1]));
  EXPECT_EQ(std::get<OdometryReading>(out[0]).timestamp_text, "0.000000");
  out.clear();
  source->Poll(kStart + milliseconds(1000), 1000, &out);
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
  source->Poll(kStart + milliseconds(1000), 1000, &out);
  EXPECT_TRUE(out.empty());
  // max_messages bounds a Poll; the rest follows in the next one.
  source->Poll(kStart + milliseconds(2000), 10, &out);
  EXPECT_EQ(out.size(), 10u);
  source->Poll(kStart + milliseconds(2000), 1000, &out);
  EXPECT_EQ(out.size(), 25u);
  const SourceProgress p = source->Progress();
  EXPECT_EQ(p.kind, "sim");
  EXPECT_THAT(p.description, HasSubstr("built-in flat"));
  EXPECT_EQ(p.state, SourceState::kRunning);
  EXPECT_EQ(p.messages, 52u);
  EXPECT_EQ(p.laser_scans, 11u);
  EXPECT_EQ(p.odometry_readings, 41u);
  EXPECT_NEAR(p.log_time_s, 2.0, 1e-9);
  EXPECT_GT(p.fraction, 0.0);
  EXPECT_LT(p.fraction, 1.0);
  EXPECT_EQ(source->scan_truth().size(), 11u);
}

TEST(SimulatorSourceTest, SpeedTwoRunsTwiceAsFast) {
  SimulatorOptions options;
  options.speed = 2.0;
  std::unique_ptr<SimulatorSource> source = MakeSource(options);
  source->Start(kStart);
  std::vector<SensorMessage> out;
  source->Poll(kStart + milliseconds(500), 1000, &out);
  ASSERT_FALSE(out.empty());
  EXPECT_NEAR(Timestamp(out.back()), 1.0, 1e-9);
  EXPECT_EQ(out.size(), 2u + 25u);
}

TEST(SimulatorSourceTest, SpeedZeroIsBoundedByMaxMessages) {
  SimulatorOptions options;
  options.speed = 0.0;
  std::unique_ptr<SimulatorSource> source = MakeSource(options);
  source->Start(kStart);
  std::vector<SensorMessage> out;
  source->Poll(kStart, 7, &out);
  EXPECT_EQ(out.size(), 7u);
  source->Poll(kStart, 7, &out);
  EXPECT_EQ(out.size(), 14u);
  source->Poll(kStart, 0, &out);
  EXPECT_EQ(out.size(), 14u);
  for (size_t i = 1; i < out.size(); ++i) EXPECT_LE(Timestamp(out[i - 1]), Timestamp(out[i]));
}

TEST(SimulatorSourceTest, ScansCarryOdometryPosesAndTruthIsKept) {
  SimulatorOptions options;
  options.speed = 0.0;
  std::unique_ptr<SimulatorSource> source = MakeSource(options);
  source->Start(kStart);
  std::vector<SensorMessage> out;
  source->Poll(kStart, 2000, &out);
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
    const SimulatedScanTruth& truth = source->scan_truth()[scans];
    EXPECT_EQ(truth.timestamp_s, scan.timestamp_s);
    ++scans;
  }
  EXPECT_EQ(scans, source->scan_truth().size());
  EXPECT_GT(max_speed, 0.3);
  EXPECT_LE(max_speed, 0.5 + 1e-9);
  // Odometry drifts away from the truth, but not wildly in 80 s.
  const SimulatedScanTruth truth = *source->last_scan_truth();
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

TEST(SimulatorSourceTest, SameSeedSameMessages) {
  SimulatorOptions options;
  options.speed = 0.0;
  std::unique_ptr<SimulatorSource> a = MakeSource(options);
  std::unique_ptr<SimulatorSource> b = MakeSource(options);
  options.seed = 2;
  std::unique_ptr<SimulatorSource> c = MakeSource(options);
  std::vector<SensorMessage> ma, mb, mc;
  for (auto* s : {a.get(), b.get(), c.get()}) s->Start(kStart);
  a->Poll(kStart, 500, &ma);
  b->Poll(kStart, 500, &mb);
  c->Poll(kStart, 500, &mc);
  ASSERT_EQ(ma.size(), 500u);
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

TEST(SimulatorSourceTest, ToursTheBuiltInFlatToTheEnd) {
  SimulatorOptions options;
  options.speed = 0.0;
  std::unique_ptr<SimulatorSource> source = MakeSource(options);
  source->Start(kStart);
  std::vector<SensorMessage> out;
  int polls = 0;
  while (source->Progress().state == SourceState::kRunning && polls < 100000) {
    out.clear();
    source->Poll(kStart, 256, &out);
    EXPECT_LE(out.size(), 256u);
    ++polls;
  }
  const SourceProgress p = source->Progress();
  EXPECT_EQ(p.state, SourceState::kFinished);
  EXPECT_GT(p.fraction, 0.95);
  EXPECT_LT(p.log_time_s, 1800.0);
  EXPECT_EQ(p.laser_scans, source->scan_truth().size());
  EXPECT_TRUE(source->explorer().finished());
  out.clear();
  source->Poll(kStart + std::chrono::hours(1), 256, &out);
  EXPECT_TRUE(out.empty());
  std::cout << "[sim] " << p.description << ": finished after " << p.log_time_s << " simulated s, "
            << p.laser_scans << " scans, " << p.odometry_readings << " odometry readings, coverage "
            << 100.0 * p.fraction << " %\n";
}

}  // namespace
}  // namespace seekmap::drivers
