// Typed conformance suites for the device interfaces: one suite per
// interface, run over every implementation (the replay's devices, the
// simulator's, and the hardware drivers against their emulators).
//
// An implementation's test defines a harness type and instantiates the
// suites its devices implement:
//
//   struct MyHarness : DeviceHarness {
//     MyHarness() { devices = CreateMyDevices(...); }
//   };
//   namespace seekmap::drivers::testing {
//   INSTANTIATE_TYPED_TEST_SUITE_P(Mine, LaserScannerConformance, MyHarness);
//   }
//
// A harness builds a fresh, unconfigured DeviceSet; Pump lets time pass for
// it (the default reads every stream at `now`, which is what makes the
// simulator step and a serial driver service its port). Tests pass time
// points; they never sleep. Streams should deliver at the first reads after
// activation (a replay of a short log or the simulator at speed 0).
#ifndef SEEKMAP_DRIVERS_INTERFACES_TESTING_CONFORMANCE_H_
#define SEEKMAP_DRIVERS_INTERFACES_TESTING_CONFORMANCE_H_

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "drivers/interfaces/device_set.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::drivers::testing {

class DeviceHarness {
 public:
  virtual ~DeviceHarness() = default;
  // Lets the devices work at `now`; appends what their streams delivered.
  virtual void Pump(SteadyTime now, std::vector<sensors::SensorMessage>* out) {
    for (SensorStreamInterface* s : devices.Streams()) s->Read(now, 256, out);
  }
  DeviceSet devices;
};

inline const SteadyTime kT0 = SteadyTime() + std::chrono::hours(10);

// Pumps (advancing 10 ms each time) until `done` or `rounds` pumps.
template <typename Done>
void PumpUntil(DeviceHarness& h, SteadyTime* now, int rounds,
               std::vector<sensors::SensorMessage>* out, Done done) {
  for (int i = 0; i < rounds && !done(); ++i) {
    *now += std::chrono::milliseconds(10);
    h.Pump(*now, out);
  }
}

// The lifecycle checks every device shares: `device` is fresh.
inline void ExpectLifecycle(DeviceInterface& device, const std::string& name) {
  EXPECT_EQ(device.state(), LifecycleState::kUnconfigured);
  EXPECT_EQ(device.Activate(kT0).code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(device.Deactivate().code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(device.Configure().ok());
  EXPECT_EQ(device.state(), LifecycleState::kInactive);
  EXPECT_EQ(device.Configure().code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(device.Activate(kT0).ok());
  EXPECT_EQ(device.state(), LifecycleState::kActive);
  EXPECT_EQ(device.Activate(kT0).code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(device.Deactivate().ok());
  EXPECT_EQ(device.state(), LifecycleState::kInactive);
  ASSERT_TRUE(device.Activate(kT0).ok());
  const DeviceHealth health = device.Health();
  EXPECT_EQ(health.name, name);
  EXPECT_FALSE(health.driver.empty());
  EXPECT_EQ(health.state, LifecycleState::kActive);
  EXPECT_EQ(health.level, HealthLevel::kOk) << health.message;
  device.Shutdown();
  EXPECT_EQ(device.state(), LifecycleState::kFinalized);
  device.Shutdown();  // idempotent
  EXPECT_EQ(device.Activate(kT0).code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(device.Health().state, LifecycleState::kFinalized);
}

inline size_t CountScans(const std::vector<sensors::SensorMessage>& m) {
  size_t n = 0;
  for (const auto& x : m) n += std::holds_alternative<sensors::LaserScan>(x) ? 1 : 0;
  return n;
}

// Odometry: OdometryReadings, and scans that carry the robot's odometry pose.
inline size_t CountOdometry(const std::vector<sensors::SensorMessage>& m) {
  size_t n = 0;
  for (const auto& x : m) {
    if (std::holds_alternative<sensors::OdometryReading>(x)) ++n;
  }
  return n;
}

// --- laser scanner -------------------------------------------------------

template <typename Harness>
class LaserScannerConformance : public ::testing::Test {
 protected:
  Harness h_;
  LaserScannerInterface& laser() { return *h_.devices.laser; }
};
TYPED_TEST_SUITE_P(LaserScannerConformance);

TYPED_TEST_P(LaserScannerConformance, LifecycleTransitionsAreChecked) {
  ASSERT_NE(this->h_.devices.laser, nullptr);
  ExpectLifecycle(this->laser(), "laser");
}

TYPED_TEST_P(LaserScannerConformance, DeliversTimestampedScansOnlyWhileActive) {
  LaserScannerInterface& laser = this->laser();
  ASSERT_NE(laser.stream(), nullptr);
  std::vector<sensors::SensorMessage> out;
  SteadyTime now = kT0;
  for (DeviceInterface* d : this->h_.devices.Devices()) ASSERT_TRUE(d->Configure().ok());
  this->h_.Pump(now, &out);
  EXPECT_EQ(CountScans(out), 0u) << "scans before activation";
  ASSERT_TRUE(laser.Activate(now).ok());
  PumpUntil(this->h_, &now, 500, &out, [&] { return CountScans(out) >= 5; });
  ASSERT_GE(CountScans(out), 5u);
  const LaserSpec spec = laser.spec();
  double last = -1e300;
  for (const auto& m : out) {
    const auto* scan = std::get_if<sensors::LaserScan>(&m);
    if (scan == nullptr) continue;
    EXPECT_GE(scan->timestamp_s, last);
    last = scan->timestamp_s;
    ASSERT_FALSE(scan->ranges_m.empty());
    if (spec.beams > 0) {
      EXPECT_EQ(static_cast<int>(scan->ranges_m.size()), spec.beams);
    }
    for (float r : scan->ranges_m) EXPECT_TRUE(std::isfinite(r) && r >= 0.0f) << r;
    EXPECT_GT(scan->angle_increment_rad, 0.0);
  }
  ASSERT_TRUE(laser.Deactivate().ok());
  out.clear();
  PumpUntil(this->h_, &now, 20, &out, [] { return false; });
  EXPECT_EQ(CountScans(out), 0u) << "scans while inactive";
  EXPECT_GE(laser.Health().counters.size(), 1u);
}

REGISTER_TYPED_TEST_SUITE_P(LaserScannerConformance, LifecycleTransitionsAreChecked,
                            DeliversTimestampedScansOnlyWhileActive);

// --- mobile base ---------------------------------------------------------

template <typename Harness>
class MobileBaseConformance : public ::testing::Test {
 protected:
  Harness h_;
  MobileBaseInterface& base() { return *h_.devices.base; }
  void ConfigureAll() {
    for (DeviceInterface* d : h_.devices.Devices()) ASSERT_TRUE(d->Configure().ok());
  }
};
TYPED_TEST_SUITE_P(MobileBaseConformance);

TYPED_TEST_P(MobileBaseConformance, LifecycleTransitionsAreChecked) {
  ASSERT_NE(this->h_.devices.base, nullptr);
  ExpectLifecycle(this->base(), "base");
}

TYPED_TEST_P(MobileBaseConformance, DeliversOdometryOnlyWhileActive) {
  MobileBaseInterface& base = this->base();
  ASSERT_NE(base.stream(), nullptr);
  this->ConfigureAll();
  std::vector<sensors::SensorMessage> out;
  SteadyTime now = kT0;
  this->h_.Pump(now, &out);
  EXPECT_EQ(CountOdometry(out), 0u);
  ASSERT_TRUE(base.Activate(now).ok());
  PumpUntil(this->h_, &now, 500, &out, [&] { return CountOdometry(out) >= 5; });
  ASSERT_GE(CountOdometry(out), 5u);
  double last = -1e300;
  for (const auto& m : out) {
    if (const auto* o = std::get_if<sensors::OdometryReading>(&m)) {
      EXPECT_GE(o->timestamp_s, last);
      last = o->timestamp_s;
      EXPECT_TRUE(std::isfinite(o->pose.x) && std::isfinite(o->pose.y) &&
                  std::isfinite(o->pose.theta));
    }
  }
  ASSERT_TRUE(base.Deactivate().ok());
  out.clear();
  PumpUntil(this->h_, &now, 20, &out, [] { return false; });
  EXPECT_EQ(CountOdometry(out), 0u);
}

TYPED_TEST_P(MobileBaseConformance, CommandsNeedAnActiveDrivableBase) {
  MobileBaseInterface& base = this->base();
  this->ConfigureAll();
  const BaseLimits limits = base.limits();
  EXPECT_EQ(base.SetVelocity({0.1, 0.0}, kT0).code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(base.Activate(kT0).ok());
  if (!limits.drivable) {
    EXPECT_EQ(base.SetVelocity({0.1, 0.0}, kT0).code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_TRUE(base.Stop().ok());
    EXPECT_EQ(base.commanded().v_mps, 0.0);
    return;
  }
  EXPECT_GT(limits.max_speed_mps, 0.0);
  EXPECT_GT(limits.max_angular_speed_radps, 0.0);
  const absl::Status nan = base.SetVelocity({std::nan(""), 0.0}, kT0);
  EXPECT_EQ(nan.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(nan.message()), ::testing::HasSubstr("v_mps"));
  ASSERT_TRUE(base.SetVelocity({10.0 * limits.max_speed_mps, -100.0}, kT0).ok());
  EXPECT_DOUBLE_EQ(base.commanded().v_mps, limits.max_speed_mps);
  EXPECT_DOUBLE_EQ(base.commanded().omega_radps, -limits.max_angular_speed_radps);
  ASSERT_TRUE(base.Stop().ok());
  EXPECT_EQ(base.commanded().v_mps, 0.0);
  EXPECT_EQ(base.commanded().omega_radps, 0.0);
  ASSERT_TRUE(base.SetVelocity({0.1, 0.1}, kT0).ok());
  ASSERT_TRUE(base.Deactivate().ok());
  EXPECT_EQ(base.commanded().v_mps, 0.0) << "deactivation stops the base";
}

TYPED_TEST_P(MobileBaseConformance, WatchdogStopsTheBaseWhenCommandsStop) {
  MobileBaseInterface& base = this->base();
  this->ConfigureAll();
  const BaseLimits limits = base.limits();
  if (!limits.drivable) GTEST_SKIP() << "not drivable: no watchdog";
  for (DeviceInterface* d : this->h_.devices.Devices()) ASSERT_TRUE(d->Activate(kT0).ok());
  std::vector<sensors::SensorMessage> out;
  ASSERT_TRUE(base.SetVelocity({0.1, 0.0}, kT0).ok());
  this->h_.Pump(kT0 + limits.command_timeout / 2, &out);
  EXPECT_DOUBLE_EQ(base.commanded().v_mps, 0.1) << "stopped before the timeout";
  this->h_.Pump(kT0 + limits.command_timeout + std::chrono::milliseconds(20), &out);
  EXPECT_EQ(base.commanded().v_mps, 0.0) << "still driving after the command timeout";
  bool counted = false;
  for (const auto& [name, value] : base.Health().counters) {
    counted = counted || (name == "watchdog_stops" && value >= 1);
  }
  EXPECT_TRUE(counted) << "health counts watchdog_stops";
}

REGISTER_TYPED_TEST_SUITE_P(MobileBaseConformance, LifecycleTransitionsAreChecked,
                            DeliversOdometryOnlyWhileActive, CommandsNeedAnActiveDrivableBase,
                            WatchdogStopsTheBaseWhenCommandsStop);

// --- pan-tilt-zoom -------------------------------------------------------

template <typename Harness>
class PanTiltZoomConformance : public ::testing::Test {
 protected:
  Harness h_;
  PanTiltZoomInterface& ptz() { return *h_.devices.ptz; }
};
TYPED_TEST_SUITE_P(PanTiltZoomConformance);

TYPED_TEST_P(PanTiltZoomConformance, LifecycleTransitionsAreChecked) {
  ASSERT_NE(this->h_.devices.ptz, nullptr);
  ExpectLifecycle(this->ptz(), "ptz");
}

TYPED_TEST_P(PanTiltZoomConformance, RefusesTargetsOutsideItsLimits) {
  PanTiltZoomInterface& ptz = this->ptz();
  for (DeviceInterface* d : this->h_.devices.Devices()) ASSERT_TRUE(d->Configure().ok());
  const PtzLimits l = ptz.limits();
  EXPECT_LT(l.min_pan_rad, l.max_pan_rad);
  EXPECT_LT(l.min_tilt_rad, l.max_tilt_rad);
  EXPECT_LE(l.min_zoom, l.max_zoom);
  EXPECT_EQ(ptz.MoveTo({0.0, 0.0, l.min_zoom}).code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(ptz.Activate(kT0).ok());
  const absl::Status pan = ptz.MoveTo({l.max_pan_rad + 0.1, 0.0, l.min_zoom});
  EXPECT_EQ(pan.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(pan.message()), ::testing::HasSubstr("pan_rad"));
  EXPECT_EQ(ptz.MoveTo({0.0, l.min_tilt_rad - 0.1, l.min_zoom}).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ptz.MoveTo({0.0, 0.0, l.max_zoom * 2.0}).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ptz.MoveTo({std::nan(""), 0.0, l.min_zoom}).code(), absl::StatusCode::kInvalidArgument);
}

TYPED_TEST_P(PanTiltZoomConformance, MovesToATargetAndSettles) {
  PanTiltZoomInterface& ptz = this->ptz();
  for (DeviceInterface* d : this->h_.devices.Devices()) {
    ASSERT_TRUE(d->Configure().ok());
    ASSERT_TRUE(d->Activate(kT0).ok());
  }
  const PtzLimits l = ptz.limits();
  const PtzPose target{0.5 * l.max_pan_rad, 0.5 * l.min_tilt_rad, 0.5 * (l.min_zoom + l.max_zoom)};
  ASSERT_TRUE(ptz.MoveTo(target).ok());
  EXPECT_TRUE(ptz.Current().moving);
  std::vector<sensors::SensorMessage> out;
  SteadyTime now = kT0;
  PumpUntil(this->h_, &now, 2000, &out, [&] { return !ptz.Current().moving; });
  const PtzState s = ptz.Current();
  EXPECT_FALSE(s.moving);
  EXPECT_NEAR(s.pose.pan_rad, target.pan_rad, 1e-3);
  EXPECT_NEAR(s.pose.tilt_rad, target.tilt_rad, 1e-3);
  EXPECT_NEAR(s.pose.zoom, target.zoom, 1e-3 * target.zoom);
}

REGISTER_TYPED_TEST_SUITE_P(PanTiltZoomConformance, LifecycleTransitionsAreChecked,
                            RefusesTargetsOutsideItsLimits, MovesToATargetAndSettles);

// --- camera --------------------------------------------------------------

template <typename Harness>
class CameraConformance : public ::testing::Test {
 protected:
  Harness h_;
  CameraInterface& camera() { return *h_.devices.camera; }
};
TYPED_TEST_SUITE_P(CameraConformance);

TYPED_TEST_P(CameraConformance, LifecycleTransitionsAreChecked) {
  ASSERT_NE(this->h_.devices.camera, nullptr);
  ExpectLifecycle(this->camera(), "camera");
}

TYPED_TEST_P(CameraConformance, DeliversFramesOfItsSpecOnlyWhileActive) {
  CameraInterface& camera = this->camera();
  for (DeviceInterface* d : this->h_.devices.Devices()) ASSERT_TRUE(d->Configure().ok());
  EXPECT_EQ(camera.LatestFrame(), nullptr);
  for (DeviceInterface* d : this->h_.devices.Devices()) ASSERT_TRUE(d->Activate(kT0).ok());
  const CameraSpec spec = camera.spec();
  EXPECT_GT(spec.width_px, 0);
  EXPECT_GT(spec.height_px, 0);
  std::vector<sensors::SensorMessage> out;
  SteadyTime now = kT0;
  PumpUntil(this->h_, &now, 500, &out, [&] { return camera.LatestFrame() != nullptr; });
  const auto first = camera.LatestFrame();
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->bgr.cols, spec.width_px);
  EXPECT_EQ(first->bgr.rows, spec.height_px);
  EXPECT_EQ(first->bgr.type(), CV_8UC3);
  PumpUntil(this->h_, &now, 500, &out,
            [&] { return camera.LatestFrame()->sequence > first->sequence; });
  const auto second = camera.LatestFrame();
  EXPECT_GT(second->sequence, first->sequence);
  EXPECT_GE(second->timestamp_s, first->timestamp_s);
  ASSERT_TRUE(camera.Deactivate().ok());
  EXPECT_EQ(camera.LatestFrame(), nullptr);
}

REGISTER_TYPED_TEST_SUITE_P(CameraConformance, LifecycleTransitionsAreChecked,
                            DeliversFramesOfItsSpecOnlyWhileActive);

}  // namespace seekmap::drivers::testing

#endif  // SEEKMAP_DRIVERS_INTERFACES_TESTING_CONFORMANCE_H_
