// The replay's devices against the interface conformance suites, and what
// is special to a replayed log.
#include "drivers/replay/replay_devices.h"

#include <cstdio>
#include <fstream>
#include <string>
#include <variant>

#include "absl/strings/str_cat.h"
#include "drivers/interfaces/testing/conformance.h"

namespace seekmap::drivers {
namespace {

// A short log: ODOM and FLASER lines alternating, 0.1 s apart.
std::string WriteLog() {
  static int n = 0;
  const std::string path =
      absl::StrCat(::testing::TempDir(), "/replay_devices_", getpid(), "_", n++, ".clf");
  std::ofstream out(path);
  for (int i = 0; i < 200; ++i) {
    const double t = 100.0 + 0.1 * i;
    const double x = 0.01 * i;
    out << "ODOM " << x << " 0 0 0.1 0 0 " << t << " host " << t << "\n";
    out << "FLASER 5 1 1 1 1 1 " << x << " 0 0 " << x << " 0 0 " << t + 0.05 << " host " << t + 0.05
        << "\n";
  }
  return path;
}

struct ReplayHarness : testing::DeviceHarness {
  ReplayHarness() {
    CarmenReplayOptions options;
    options.path = WriteLog();
    options.speed = 0.0;
    devices = CreateReplayDevices(options);
  }
};

TEST(ReplayDevicesTest, OneStreamKeepsTheLogsOrder) {
  ReplayHarness h;
  ASSERT_EQ(h.devices.Streams().size(), 1u);
  EXPECT_EQ(h.devices.laser->stream(), h.devices.base->stream());
  for (DeviceInterface* d : h.devices.Devices()) {
    ASSERT_TRUE(d->Configure().ok());
    ASSERT_TRUE(d->Activate(testing::kT0).ok());
  }
  std::vector<sensors::SensorMessage> out;
  h.Pump(testing::kT0, &out);
  ASSERT_GE(out.size(), 10u);
  for (size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(std::holds_alternative<sensors::LaserScan>(out[i]), i % 2 == 1) << i;
  }
  EXPECT_FALSE(h.devices.base->limits().drivable);
}

TEST(ReplayDevicesTest, AMissingLogFailsConfigureNamingThePath) {
  CarmenReplayOptions options;
  options.path = "/nonexistent/log.clf";
  DeviceSet set = CreateReplayDevices(options);
  const absl::Status s = set.laser->Configure();
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(s.message()), ::testing::HasSubstr("/nonexistent/log.clf"));
  EXPECT_EQ(set.laser->state(), LifecycleState::kUnconfigured);
  EXPECT_EQ(set.base->Configure(), s);
}

}  // namespace

namespace testing {
// A replayed log has no pan-tilt-zoom unit and no camera.
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(PanTiltZoomConformance);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(CameraConformance);
INSTANTIATE_TYPED_TEST_SUITE_P(Replay, LaserScannerConformance, ReplayHarness);
INSTANTIATE_TYPED_TEST_SUITE_P(Replay, MobileBaseConformance, ReplayHarness);
}  // namespace testing
}  // namespace seekmap::drivers
