#ifndef SEEKMAP_DRIVERS_INTERFACES_MOBILE_BASE_H_
#define SEEKMAP_DRIVERS_INTERFACES_MOBILE_BASE_H_

#include <chrono>

#include "absl/status/status.h"
#include "drivers/interfaces/device.h"
#include "drivers/interfaces/sensor_stream.h"

namespace seekmap::drivers {

// Velocities in the robot frame: forward m/s, counter-clockwise rad/s.
struct VelocityCommand {
  double v_mps = 0.0;
  double omega_radps = 0.0;
};

struct BaseLimits {
  // Whether the base takes velocity commands at all (a replayed log does not).
  bool drivable = false;
  double max_speed_mps = 0.0;
  double max_angular_speed_radps = 0.0;
  // The command watchdog: a base that has had no SetVelocity for this long
  // stops by itself (a client that died must not leave it driving).
  std::chrono::milliseconds command_timeout{500};
};

// A mobile base (PowerBot over P2OS, the simulator's, a replayed log's):
// wheel odometry out on its stream, velocity commands in.
//
// Thread-safety: SetVelocity, Stop and commanded() may be called from any
// one client thread at a time (the runtime's task loop) while the intake
// loop reads the stream; implementations synchronise the two.
class MobileBaseInterface : public DeviceInterface {
 public:
  virtual BaseLimits limits() const = 0;
  // The stream that carries this base's sensors::OdometryReadings.
  virtual SensorStreamInterface* stream() = 0;
  // The velocity to hold until the next command, clamped to the limits.
  // FailedPrecondition when not active or not drivable; InvalidArgument for
  // non-finite values (naming the field).
  virtual absl::Status SetVelocity(const VelocityCommand& command, SteadyTime now) = 0;
  // Zero velocity at once. OK when not drivable or not active (nothing moves).
  virtual absl::Status Stop() = 0;
  // The velocity the base is commanded to now: zero after Stop, Deactivate or
  // the watchdog.
  virtual VelocityCommand commanded() const = 0;
};

// The command watchdog of BaseLimits, once for every base driver: the driver
// reports each command (Commanded) and asks, whenever it services its device
// (Expired), whether the base must stop now.
//
// Thread-compatible: the driver serialises calls (under its own lock).
class CommandWatchdog {
 public:
  explicit CommandWatchdog(std::chrono::milliseconds timeout) : timeout_(timeout) {}
  void Commanded(SteadyTime now, bool moving) {
    last_command_ = now;
    armed_ = moving;
  }
  void Disarm() { armed_ = false; }
  // True once per silence: `now` is past the last moving command + timeout.
  bool Expired(SteadyTime now) {
    if (!armed_ || now - last_command_ < timeout_) return false;
    armed_ = false;
    ++fired_;
    return true;
  }
  uint64_t fired() const { return fired_; }

 private:
  std::chrono::milliseconds timeout_;
  SteadyTime last_command_{};
  bool armed_ = false;
  uint64_t fired_ = 0;
};

}  // namespace seekmap::drivers

#endif  // SEEKMAP_DRIVERS_INTERFACES_MOBILE_BASE_H_
