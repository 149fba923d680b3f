#ifndef SEEKMAP_DAEMON_SERVICE_ROBOT_SERVICE_H_
#define SEEKMAP_DAEMON_SERVICE_ROBOT_SERVICE_H_

#include <functional>

#include "absl/status/status.h"
#include "daemon/service/context.h"
#include "seekmap/v1/robot_service.pb.h"

namespace seekmap::service {

// seekmap.v1.RobotService (status, pose stream) and the daemon's health.
class RobotService {
 public:
  explicit RobotService(ServiceContext* context) : ctx_(context) {}

  absl::Status GetStatus(const v1::GetStatusRequest& req, v1::GetStatusResponse* resp) noexcept;
  // Server stream: calls `write` with each PoseUpdate until `write` returns
  // false (client gone), `cancelled` returns true, or the daemon shuts down.
  // Blocks the calling thread for the stream's life.
  absl::Status StreamPose(const v1::StreamPoseRequest& req,
                          const std::function<bool(const v1::PoseUpdate&)>& write,
                          const std::function<bool()>& cancelled) noexcept;

  // True while every real-time loop is healthy and the daemon is not
  // shutting down (grpc.health.v1 and REST /v1/health).
  bool Serving() const noexcept;
  bool shutting_down() const noexcept { return ctx_->shutting_down.load(); }

 private:
  ServiceContext* ctx_;
};

}  // namespace seekmap::service

#endif  // SEEKMAP_DAEMON_SERVICE_ROBOT_SERVICE_H_
