#include "daemon/service/robot_service.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include "core/common/status_macros.h"
#include "daemon/convert/api.h"
#include "daemon/service/validate.h"

namespace seekmap::service {

bool RobotService::Serving() const noexcept {
  if (ctx_->shutting_down.load()) return false;
  try {
    return ctx_->runtime->UnhealthyLoops().empty();
  } catch (...) {
    return false;
  }
}

absl::Status RobotService::GetStatus(const v1::GetStatusRequest&,
                                     v1::GetStatusResponse* resp) noexcept {
  return Guard("GetStatus", [&]() -> absl::Status {
    resp->set_version(ctx_->version);
    convert::ToProto(
        std::chrono::duration_cast<std::chrono::microseconds>(ctx_->started_wall.time_since_epoch())
            .count(),
        resp->mutable_started_at());
    resp->set_uptime_s(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - ctx_->started_steady)
            .count());
    const runtime::Runtime& rt = *ctx_->runtime;
    convert::ToProto(rt.devices().kind, *rt.intake().Status(), resp->mutable_source());
    bool healthy = !ctx_->shutting_down.load();
    for (const runtime::LoopStats& loop : rt.LoopStatsNow()) {
      convert::ToProto(loop, resp->add_loops());
      healthy = healthy && loop.healthy;
    }
    resp->set_healthy(healthy);
    const auto mapping = ctx_->mapper().status();
    convert::ToProto(mapping->pose, resp->mutable_pose());
    resp->set_mapping_mode(convert::ToProto(mapping->mode));
    resp->set_localized(mapping->localized);
    resp->set_localization_score(mapping->localization_score);
    resp->set_localization_hypotheses(static_cast<uint32_t>(mapping->localization_hypotheses));
    resp->set_localization_ambiguous(mapping->localization_hypotheses > 1);
    const auto products = ctx_->mapper().products();
    if (products->consistency.has_value() && !products->consistency->too_large) {
      convert::ToProto(*products->consistency, products->consistency_nodes,
                       resp->mutable_consistency());
    }
    SEEKMAP_ASSIGN_OR_RETURN(const store::MapRecord active, ctx_->store->ActiveMap());
    resp->set_active_map(active.name);
    return absl::OkStatus();
  });
}

absl::Status RobotService::StreamPose(const v1::StreamPoseRequest& req,
                                      const std::function<bool(const v1::PoseUpdate&)>& write,
                                      const std::function<bool()>& cancelled) noexcept {
  return Guard("StreamPose", [&]() -> absl::Status {
    SEEKMAP_RETURN_IF_ERROR(Validate(req));
    const double rate = req.rate_hz() == 0.0 ? 10.0 : req.rate_hz();
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / rate));
    constexpr auto kHeartbeat = std::chrono::seconds(1);
    std::shared_ptr<const runtime::MapperStatus> last;
    auto last_sent = std::chrono::steady_clock::time_point{};
    while (!ctx_->shutting_down.load() && !cancelled()) {
      const auto now = std::chrono::steady_clock::now();
      auto status = ctx_->mapper().status();
      const bool changed = !last || status->laser_scans != last->laser_scans ||
                           status->odometry_readings != last->odometry_readings;
      if (changed || now - last_sent >= kHeartbeat) {
        v1::PoseUpdate update;
        update.set_timestamp_s(status->last_scan_time_s);
        convert::ToProto(status->pose, update.mutable_pose());
        update.set_laser_scans(status->laser_scans);
        update.set_localized(status->mode != runtime::MappingMode::kLocalizing ||
                             status->localized);
        if (!write(update)) break;
        last = std::move(status);
        last_sent = now;
      }
      // Short sleeps so that a shutdown or a cancel ends the stream quickly.
      const auto wake = now + period;
      while (std::chrono::steady_clock::now() < wake && !ctx_->shutting_down.load()) {
        std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
            wake - std::chrono::steady_clock::now(), std::chrono::milliseconds(50)));
      }
    }
    return absl::OkStatus();
  });
}

}  // namespace seekmap::service
