#ifndef SEEKMAP_DRIVERS_INTERFACES_DEVICE_H_
#define SEEKMAP_DRIVERS_INTERFACES_DEVICE_H_

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"

namespace seekmap::drivers {

using SteadyTime = std::chrono::steady_clock::time_point;

// The lifecycle every device goes through, after ROS 2 managed nodes (and
// nav2's lifecycle nodes):
//
//   kUnconfigured --Configure--> kInactive --Activate--> kActive
//        ^                          |  ^                    |
//        |                          |  +----Deactivate------+
//        +------(Shutdown from any state)------> kFinalized
//
// Configure opens and checks the device (a port, a file, a world) and may
// take a while; it delivers no data. Activate starts the data (streaming,
// pacing, accepting commands). Deactivate stops it (a base stops its
// motors) but keeps the device open; Activate may follow again. Shutdown
// releases everything; nothing follows it.
enum class LifecycleState { kUnconfigured, kInactive, kActive, kFinalized };
const char* LifecycleStateName(LifecycleState state);

enum class HealthLevel { kOk, kWarning, kError };
const char* HealthLevelName(HealthLevel level);

// What a device says about itself: its state, whether it works, what went
// wrong last, and its counters (telegrams, errors, reconnects, ...).
struct DeviceHealth {
  std::string name;    // the device's role: "laser", "base", "ptz", "camera"
  std::string driver;  // "replay", "sim", ...
  LifecycleState state = LifecycleState::kUnconfigured;
  HealthLevel level = HealthLevel::kOk;
  // Why level is not kOk (empty when kOk), or the last error seen.
  std::string message;
  std::vector<std::pair<std::string, uint64_t>> counters;
};

// A device: lifecycle and health. Every device interface (laser scanner,
// mobile base, pan-tilt-zoom unit, camera) extends it; one object is one
// device with a lifecycle of its own.
//
// Thread-safety: the lifecycle calls come from one controlling thread (the
// runtime's); state() and Health() from any thread.
class DeviceInterface {
 public:
  DeviceInterface() = default;
  DeviceInterface(const DeviceInterface&) = delete;
  DeviceInterface& operator=(const DeviceInterface&) = delete;
  virtual ~DeviceInterface() = default;

  // Transitions; FailedPrecondition from the wrong state (naming both),
  // else the device's own error (the state is unchanged then).
  virtual absl::Status Configure() = 0;
  virtual absl::Status Activate(SteadyTime now) = 0;
  virtual absl::Status Deactivate() = 0;
  // Idempotent; from any state.
  virtual void Shutdown() = 0;

  virtual LifecycleState state() const = 0;
  virtual DeviceHealth Health() const = 0;
};

// The lifecycle state machine, once for every driver: a driver derives from
// its interface through this and implements the On* hooks (called with the
// transition already checked; a failing hook leaves the state unchanged).
template <typename Interface>
class LifecycleDevice : public Interface {
 public:
  absl::Status Configure() final {
    absl::MutexLock lock(&transition_mu_);
    if (absl::Status s = Expect(LifecycleState::kUnconfigured, "Configure"); !s.ok()) return s;
    if (absl::Status s = OnConfigure(); !s.ok()) return s;
    SetState(LifecycleState::kInactive);
    return absl::OkStatus();
  }
  absl::Status Activate(SteadyTime now) final {
    absl::MutexLock lock(&transition_mu_);
    if (absl::Status s = Expect(LifecycleState::kInactive, "Activate"); !s.ok()) return s;
    if (absl::Status s = OnActivate(now); !s.ok()) return s;
    SetState(LifecycleState::kActive);
    return absl::OkStatus();
  }
  absl::Status Deactivate() final {
    absl::MutexLock lock(&transition_mu_);
    if (absl::Status s = Expect(LifecycleState::kActive, "Deactivate"); !s.ok()) return s;
    if (absl::Status s = OnDeactivate(); !s.ok()) return s;
    SetState(LifecycleState::kInactive);
    return absl::OkStatus();
  }
  void Shutdown() final {
    absl::MutexLock lock(&transition_mu_);
    const LifecycleState was = state();
    if (was == LifecycleState::kFinalized) return;
    if (was == LifecycleState::kActive) (void)OnDeactivate();
    OnShutdown();
    SetState(LifecycleState::kFinalized);
  }
  LifecycleState state() const final {
    absl::MutexLock lock(&state_mu_);
    return state_;
  }

 protected:
  LifecycleDevice() = default;
  // Drivers call Shutdown() in their own destructor (the hooks are theirs).
  ~LifecycleDevice() override = default;

  virtual absl::Status OnConfigure() { return absl::OkStatus(); }
  virtual absl::Status OnActivate(SteadyTime /*now*/) { return absl::OkStatus(); }
  virtual absl::Status OnDeactivate() { return absl::OkStatus(); }
  virtual void OnShutdown() {}
  bool active() const { return state() == LifecycleState::kActive; }

 private:
  absl::Status Expect(LifecycleState wanted, const char* transition) const {
    const LifecycleState now = state();
    if (now == wanted) return absl::OkStatus();
    return absl::FailedPreconditionError(std::string(transition) + " needs state " +
                                         LifecycleStateName(wanted) + ", the device is " +
                                         LifecycleStateName(now));
  }
  void SetState(LifecycleState s) {
    absl::MutexLock lock(&state_mu_);
    state_ = s;
  }

  // Serialises transitions; state_mu_ only guards the value (read anywhere).
  absl::Mutex transition_mu_;
  mutable absl::Mutex state_mu_;
  LifecycleState state_ ABSL_GUARDED_BY(state_mu_) = LifecycleState::kUnconfigured;
};

}  // namespace seekmap::drivers

#endif  // SEEKMAP_DRIVERS_INTERFACES_DEVICE_H_
