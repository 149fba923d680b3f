#include "drivers/replay/replay_devices.h"

#include <atomic>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"

namespace seekmap::drivers {
namespace {

// The stream both devices hand out: the log once opened, filtered by which
// of the devices is active.
class ReplaySession final : public SensorStreamInterface {
 public:
  explicit ReplaySession(CarmenReplayOptions options) : options_(std::move(options)) {}

  // Opens the log once; later calls repeat the first result.
  absl::Status Open() {
    absl::MutexLock lock(&mu_);
    if (opened_) return open_status_;
    opened_ = true;
    auto replay = CarmenReplay::Open(options_);
    if (!replay.ok()) {
      open_status_ = replay.status();
      return open_status_;
    }
    replay_ = *std::move(replay);
    return absl::OkStatus();
  }
  void Start(SteadyTime now) {
    absl::MutexLock lock(&mu_);
    if (replay_) replay_->Start(now);
  }
  void SetActive(bool laser, bool active) { (laser ? laser_active_ : base_active_).store(active); }

  void Read(SteadyTime now, size_t max_messages,
            std::vector<sensors::SensorMessage>* out) override {
    const bool laser = laser_active_.load(), base = base_active_.load();
    if (!laser && !base) return;
    absl::MutexLock lock(&mu_);
    if (!replay_) return;
    const size_t first = out->size();
    replay_->Read(now, max_messages, out);
    if (laser && base) return;
    // Drop what belongs to an inactive device (counted as skipped).
    size_t kept = first;
    for (size_t i = first; i < out->size(); ++i) {
      const bool is_scan = std::holds_alternative<sensors::LaserScan>((*out)[i]);
      if (is_scan ? laser : base) {
        if (kept != i) (*out)[kept] = std::move((*out)[i]);
        ++kept;
      } else {
        ++dropped_;
      }
    }
    out->resize(kept);
  }

  StreamStatus status() const override {
    absl::MutexLock lock(&mu_);
    StreamStatus s;
    s.description = options_.path;
    if (replay_) s = replay_->status();
    if (!open_status_.ok()) {
      s.state = StreamState::kFailed;
      s.error = std::string(open_status_.message());
    }
    s.speed = options_.speed;
    s.skipped += dropped_;
    return s;
  }

  DeviceHealth Health(const char* name, LifecycleState state) const {
    const StreamStatus s = status();
    DeviceHealth h;
    h.name = name;
    h.driver = "replay";
    h.state = state;
    if (s.state == StreamState::kFailed) {
      h.level = HealthLevel::kError;
      h.message = s.error;
    }
    h.counters = {{"messages", s.messages},
                  {"laser_scans", s.laser_scans},
                  {"odometry_readings", s.odometry_readings},
                  {"skipped", s.skipped}};
    return h;
  }

 private:
  const CarmenReplayOptions options_;
  std::atomic<bool> laser_active_{false};
  std::atomic<bool> base_active_{false};
  // Lifecycle calls (controlling thread) and Read/status (intake thread)
  // meet here; the replay itself is only ever used by one at a time.
  mutable absl::Mutex mu_;
  bool opened_ ABSL_GUARDED_BY(mu_) = false;
  absl::Status open_status_ ABSL_GUARDED_BY(mu_);
  std::unique_ptr<CarmenReplay> replay_ ABSL_GUARDED_BY(mu_);
  uint64_t dropped_ ABSL_GUARDED_BY(mu_) = 0;
};

template <typename Interface>
class ReplayDevice : public LifecycleDevice<Interface> {
 public:
  ReplayDevice(std::shared_ptr<ReplaySession> session, bool laser)
      : session_(std::move(session)), laser_(laser) {}
  ~ReplayDevice() override { this->Shutdown(); }
  SensorStreamInterface* stream() override { return session_.get(); }
  DeviceHealth Health() const override {
    return session_->Health(laser_ ? "laser" : "base", this->state());
  }

 protected:
  absl::Status OnConfigure() override { return session_->Open(); }
  absl::Status OnActivate(SteadyTime now) override {
    session_->Start(now);
    session_->SetActive(laser_, true);
    return absl::OkStatus();
  }
  absl::Status OnDeactivate() override {
    session_->SetActive(laser_, false);
    return absl::OkStatus();
  }
  void OnShutdown() override { session_->SetActive(laser_, false); }

  std::shared_ptr<ReplaySession> session_;
  const bool laser_;
};

class ReplayLaser final : public ReplayDevice<LaserScannerInterface> {
 public:
  explicit ReplayLaser(std::shared_ptr<ReplaySession> session)
      : ReplayDevice(std::move(session), true) {}
  // A log does not say: the scans carry their own geometry.
  LaserSpec spec() const override { return {}; }
};

class ReplayBase final : public ReplayDevice<MobileBaseInterface> {
 public:
  explicit ReplayBase(std::shared_ptr<ReplaySession> session)
      : ReplayDevice(std::move(session), false) {}
  BaseLimits limits() const override { return {}; }  // not drivable
  absl::Status SetVelocity(const VelocityCommand&, SteadyTime) override {
    return absl::FailedPreconditionError("the base is a replayed log: it cannot be driven");
  }
  absl::Status Stop() override { return absl::OkStatus(); }
  VelocityCommand commanded() const override { return {}; }
};

}  // namespace

DeviceSet CreateReplayDevices(const CarmenReplayOptions& options) {
  auto session = std::make_shared<ReplaySession>(options);
  DeviceSet set;
  set.kind = "replay";
  set.description = options.path;
  set.laser = std::make_unique<ReplayLaser>(session);
  set.base = std::make_unique<ReplayBase>(session);
  return set;
}

}  // namespace seekmap::drivers
