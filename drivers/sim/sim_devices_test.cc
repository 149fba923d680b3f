// The simulator's devices against the interface conformance suites.
#include "drivers/interfaces/testing/conformance.h"
#include "drivers/sim/simulator.h"

namespace seekmap::drivers {
namespace {

struct SimHarness : testing::DeviceHarness {
  SimHarness() {
    SimulatorOptions options;
    options.speed = 0.0;  // streams deliver at every read
    devices = CreateSimulatorDevices(options);
  }
};

}  // namespace

namespace testing {
INSTANTIATE_TYPED_TEST_SUITE_P(Sim, LaserScannerConformance, SimHarness);
INSTANTIATE_TYPED_TEST_SUITE_P(Sim, MobileBaseConformance, SimHarness);
INSTANTIATE_TYPED_TEST_SUITE_P(Sim, PanTiltZoomConformance, SimHarness);
INSTANTIATE_TYPED_TEST_SUITE_P(Sim, CameraConformance, SimHarness);
}  // namespace testing
}  // namespace seekmap::drivers
