#include "daemon/runtime/sensor_intake.h"

#include <algorithm>
#include <iterator>
#include <variant>

namespace seekmap::runtime {
namespace {

double TimestampOf(const sensors::SensorMessage& m) {
  return std::visit([](const auto& x) { return x.timestamp_s; }, m);
}

int Severity(drivers::StreamState s) {
  switch (s) {
    case drivers::StreamState::kFailed:
      return 3;
    case drivers::StreamState::kRunning:
      return 2;
    case drivers::StreamState::kIdle:
      return 1;
    case drivers::StreamState::kFinished:
      return 0;
  }
  return 0;
}

}  // namespace

SensorIntake::SensorIntake(std::vector<drivers::SensorStreamInterface*> streams, SensorQueue* out)
    : streams_(std::move(streams)), out_(out) {
  status_.Publish(std::make_shared<const drivers::StreamStatus>(Combined()));
}

drivers::StreamStatus SensorIntake::Combined() const {
  drivers::StreamStatus all;
  for (size_t i = 0; i < streams_.size(); ++i) {
    const drivers::StreamStatus s = streams_[i]->status();
    if (i == 0) {
      all = s;
      continue;
    }
    all.description += " + " + s.description;
    if (Severity(s.state) > Severity(all.state)) all.state = s.state;
    all.messages += s.messages;
    all.laser_scans += s.laser_scans;
    all.odometry_readings += s.odometry_readings;
    all.skipped += s.skipped;
    all.time_s = std::max(all.time_s, s.time_s);
    if (all.error.empty()) all.error = s.error;
  }
  return all;
}

void SensorIntake::Cycle(drivers::SteadyTime now) {
  size_t room = out_->FreeSpace();
  if (streams_.size() == 1) {
    if (room > 0) streams_[0]->Read(now, room, &batch_);
  } else {
    for (drivers::SensorStreamInterface* s : streams_) {
      if (room == 0) break;
      const size_t before = batch_.size();
      s->Read(now, room, &batch_);
      room -= batch_.size() - before;
      // Each stream's messages are in order: merge them by time.
      std::inplace_merge(
          batch_.begin(), batch_.begin() + static_cast<std::ptrdiff_t>(before), batch_.end(),
          [](const auto& a, const auto& b) { return TimestampOf(a) < TimestampOf(b); });
    }
  }
  if (!batch_.empty()) out_->PushAll(&batch_);
  // The status is for people and status calls: 10 Hz is plenty, and keeps
  // the allocation off most cycles.
  if (now - last_publish_ >= std::chrono::milliseconds(100)) {
    status_.Publish(std::make_shared<const drivers::StreamStatus>(Combined()));
    last_publish_ = now;
  }
}

}  // namespace seekmap::runtime
