#include "daemon/sensor_intake.h"

namespace seekmap::daemon {

SensorIntake::SensorIntake(std::unique_ptr<sensors::SensorSourceInterface> source,
                           MessageQueue* out)
    : source_(std::move(source)), out_(out) {
  auto idle = std::make_shared<sensors::SourceProgress>();
  if (source_) {
    *idle = source_->Progress();
  } else {
    idle->kind = "none";
    idle->state = sensors::SourceState::kIdle;
  }
  progress_.Publish(std::move(idle));
}

void SensorIntake::Cycle() {
  if (!source_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!started_) {
    source_->Start(now);
    started_ = true;
  }
  const size_t room = out_->FreeSpace();
  if (room > 0) {
    source_->Poll(now, room, &batch_);
    if (!batch_.empty()) out_->PushAll(&batch_);
  }
  // Progress is for people and status calls: 10 Hz is plenty, and keeps
  // the allocation off most cycles.
  if (now - last_publish_ >= std::chrono::milliseconds(100)) {
    progress_.Publish(std::make_shared<const sensors::SourceProgress>(source_->Progress()));
    last_publish_ = now;
  }
}

}  // namespace seekmap::daemon
