// Shared definitions of the device interfaces (names, checks, DeviceSet).
#include <cmath>

#include "absl/strings/str_cat.h"
#include "drivers/interfaces/device.h"
#include "drivers/interfaces/device_set.h"
#include "drivers/interfaces/pan_tilt_zoom.h"
#include "drivers/interfaces/sensor_stream.h"

namespace seekmap::drivers {

const char* LifecycleStateName(LifecycleState state) {
  switch (state) {
    case LifecycleState::kUnconfigured:
      return "unconfigured";
    case LifecycleState::kInactive:
      return "inactive";
    case LifecycleState::kActive:
      return "active";
    case LifecycleState::kFinalized:
      return "finalized";
  }
  return "?";
}

const char* HealthLevelName(HealthLevel level) {
  switch (level) {
    case HealthLevel::kOk:
      return "ok";
    case HealthLevel::kWarning:
      return "warning";
    case HealthLevel::kError:
      return "error";
  }
  return "?";
}

const char* StreamStateName(StreamState state) {
  switch (state) {
    case StreamState::kIdle:
      return "idle";
    case StreamState::kRunning:
      return "running";
    case StreamState::kFinished:
      return "finished";
    case StreamState::kFailed:
      return "failed";
  }
  return "?";
}

absl::Status CheckPtzTarget(const PtzPose& target, const PtzLimits& limits) {
  const auto check = [](const char* axis, double v, double lo, double hi) {
    if (std::isfinite(v) && v >= lo && v <= hi) return absl::OkStatus();
    return absl::InvalidArgumentError(absl::StrCat(axis, ": ", v, " is outside ", lo, "..", hi));
  };
  if (absl::Status s = check("pan_rad", target.pan_rad, limits.min_pan_rad, limits.max_pan_rad);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = check("tilt_rad", target.tilt_rad, limits.min_tilt_rad, limits.max_tilt_rad);
      !s.ok()) {
    return s;
  }
  return check("zoom", target.zoom, limits.min_zoom, limits.max_zoom);
}

std::vector<SensorStreamInterface*> DeviceSet::Streams() const {
  std::vector<SensorStreamInterface*> out;
  for (SensorStreamInterface* s :
       {laser ? laser->stream() : nullptr, base ? base->stream() : nullptr}) {
    if (s != nullptr && (out.empty() || out.front() != s)) out.push_back(s);
  }
  return out;
}

std::vector<DeviceInterface*> DeviceSet::Devices() const {
  std::vector<DeviceInterface*> out;
  for (DeviceInterface* d :
       std::initializer_list<DeviceInterface*>{laser.get(), base.get(), ptz.get(), camera.get()}) {
    if (d != nullptr) out.push_back(d);
  }
  return out;
}

}  // namespace seekmap::drivers
