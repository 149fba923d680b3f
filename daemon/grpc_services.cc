#include "daemon/grpc_services.h"

#include <chrono>
#include <thread>

namespace seekmap::daemon {
namespace {

using grpc::health::v1::HealthCheckResponse;

bool KnownService(const std::string& name) {
  return name.empty() || name == "seekmap.v1.RobotService" || name == "seekmap.v1.RoomService" ||
         name == "seekmap.v1.ObjectService" || name == "seekmap.v1.MapService" ||
         name == "grpc.health.v1.Health";
}

HealthCheckResponse::ServingStatus StatusOf(SeekmapApi* api) {
  return api->Serving() ? HealthCheckResponse::SERVING : HealthCheckResponse::NOT_SERVING;
}

}  // namespace

grpc::Status HealthServiceImpl::Check(grpc::ServerContext*,
                                      const grpc::health::v1::HealthCheckRequest* req,
                                      HealthCheckResponse* resp) {
  if (!KnownService(req->service())) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        "service: unknown service '" + req->service() + "'");
  }
  resp->set_status(StatusOf(api_));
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
        KnownService(req->service()) ? StatusOf(api_) : HealthCheckResponse::SERVICE_UNKNOWN;
    if (now != last) {
      resp.set_status(now);
      if (!writer->Write(resp)) break;
      last = now;
    }
    if (api_->shutting_down()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return grpc::Status::OK;
}

}  // namespace seekmap::daemon
