#include <chrono>

#include "drivers/interfaces/device_set.h"
#include "drivers/interfaces/mobile_base.h"
#include "drivers/interfaces/pan_tilt_zoom.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::drivers {
namespace {

using std::chrono::milliseconds;
using ::testing::HasSubstr;

TEST(CommandWatchdogTest, FiresOncePerSilenceAfterAMovingCommand) {
  const SteadyTime t0 = SteadyTime() + std::chrono::hours(1);
  CommandWatchdog w(milliseconds(500));
  EXPECT_FALSE(w.Expired(t0 + milliseconds(10000))) << "nothing commanded yet";
  w.Commanded(t0, /*moving=*/true);
  EXPECT_FALSE(w.Expired(t0 + milliseconds(499)));
  EXPECT_TRUE(w.Expired(t0 + milliseconds(500)));
  EXPECT_FALSE(w.Expired(t0 + milliseconds(900))) << "fires once";
  EXPECT_EQ(w.fired(), 1u);
  w.Commanded(t0 + milliseconds(1000), /*moving=*/false);
  EXPECT_FALSE(w.Expired(t0 + milliseconds(5000))) << "a stop command needs no watchdog";
  w.Commanded(t0 + milliseconds(6000), true);
  w.Disarm();
  EXPECT_FALSE(w.Expired(t0 + milliseconds(9000)));
  EXPECT_EQ(w.fired(), 1u);
}

TEST(PtzTargetTest, NamesTheAxisOutsideItsRange) {
  PtzLimits l;
  l.min_pan_rad = -1.0;
  l.max_pan_rad = 1.0;
  l.min_tilt_rad = -0.5;
  l.max_tilt_rad = 1.5;
  l.min_zoom = 1.0;
  l.max_zoom = 16.0;
  EXPECT_TRUE(CheckPtzTarget({0.5, 0.0, 4.0}, l).ok());
  EXPECT_THAT(std::string(CheckPtzTarget({1.5, 0.0, 4.0}, l).message()), HasSubstr("pan_rad"));
  EXPECT_THAT(std::string(CheckPtzTarget({0.0, -1.0, 4.0}, l).message()), HasSubstr("tilt_rad"));
  EXPECT_THAT(std::string(CheckPtzTarget({0.0, 0.0, 20.0}, l).message()), HasSubstr("zoom"));
}

TEST(DeviceSetTest, AnEmptySetHasNoDevicesAndNoStreams) {
  DeviceSet none;
  EXPECT_EQ(none.kind, "none");
  EXPECT_TRUE(none.Devices().empty());
  EXPECT_TRUE(none.Streams().empty());
}

}  // namespace
}  // namespace seekmap::drivers
