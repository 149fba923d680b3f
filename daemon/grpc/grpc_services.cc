#include "daemon/grpc/grpc_services.h"

#include <chrono>
#include <thread>

namespace seekmap::rpc {
namespace {

using grpc::health::v1::HealthCheckResponse;

bool KnownService(const std::string& name) {
  return name.empty() || name == "seekmap.v1.RobotService" || name == "seekmap.v1.RoomService" ||
         name == "seekmap.v1.ObjectService" || name == "seekmap.v1.MapService" ||
         name == "seekmap.v1.SearchService" || name == "grpc.health.v1.Health";
}

HealthCheckResponse::ServingStatus StatusOf(service::RobotService* robot) {
  return robot->Serving() ? HealthCheckResponse::SERVING : HealthCheckResponse::NOT_SERVING;
}

}  // namespace

grpc::Status ToGrpc(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), std::string(status.message()));
}

grpc::Status HealthServiceImpl::Check(grpc::ServerContext*,
                                      const grpc::health::v1::HealthCheckRequest* req,
                                      HealthCheckResponse* resp) {
  if (!KnownService(req->service())) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        "service: unknown service '" + req->service() + "'");
  }
  resp->set_status(StatusOf(robot_));
  return grpc::Status::OK;
}

grpc::Status HealthServiceImpl::Watch(grpc::ServerContext* ctx,
                                      const grpc::health::v1::HealthCheckRequest* req,
                                      grpc::ServerWriter<HealthCheckResponse>* writer) {
  HealthCheckResponse resp;
  auto last = HealthCheckResponse::UNKNOWN;
  // Polls the loops' health; a Watch ends when the client cancels or the
  // daemon shuts down (after sending NOT_SERVING).
  while (!ctx->IsCancelled()) {
    const auto now =
        KnownService(req->service()) ? StatusOf(robot_) : HealthCheckResponse::SERVICE_UNKNOWN;
    if (now != last) {
      resp.set_status(now);
      if (!writer->Write(resp)) break;
      last = now;
    }
    if (robot_->shutting_down()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return grpc::Status::OK;
}

}  // namespace seekmap::rpc
