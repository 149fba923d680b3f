#include "daemon/grpc/grpc_server.h"

#include "absl/strings/str_cat.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/server_builder.h"

namespace seekmap::rpc {

absl::StatusOr<std::unique_ptr<GrpcServer>> GrpcServer::Start(const Options& options,
                                                              const Services& services) {
  std::unique_ptr<GrpcServer> s(new GrpcServer());
  s->robot_ = std::make_unique<RobotServiceImpl>(services.robot);
  s->rooms_ = std::make_unique<RoomServiceImpl>(services.rooms);
  s->objects_ = std::make_unique<ObjectServiceImpl>(services.objects);
  s->maps_ = std::make_unique<MapServiceImpl>(services.maps);
  s->search_ = std::make_unique<SearchServiceImpl>(services.search);
  s->health_ = std::make_unique<HealthServiceImpl>(services.robot);

  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int selected_port = 0;
  builder.AddListeningPort(options.listen, grpc::InsecureServerCredentials(), &selected_port);
  builder.SetMaxReceiveMessageSize(options.max_request_bytes);
  builder.SetMaxSendMessageSize(options.max_response_bytes);
  // The sync server's threads poll their completion queue with this timeout;
  // gRPC's default of 1 s adds up to a second to every shutdown.
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::CQ_TIMEOUT_MSEC, 50);
  builder.RegisterService(s->robot_.get());
  builder.RegisterService(s->rooms_.get());
  builder.RegisterService(s->objects_.get());
  builder.RegisterService(s->maps_.get());
  builder.RegisterService(s->search_.get());
  builder.RegisterService(s->health_.get());
  s->server_ = builder.BuildAndStart();
  const bool is_unix = options.listen.rfind("unix:", 0) == 0;
  if (!s->server_ || (!is_unix && selected_port == 0)) {
    return absl::UnavailableError(
        absl::StrCat("listen: cannot serve gRPC on ", options.listen, " (in use or not allowed)"));
  }
  s->address_ = is_unix ? options.listen
                        : absl::StrCat(options.listen.substr(0, options.listen.rfind(':')), ":",
                                       selected_port);
  return s;
}

GrpcServer::~GrpcServer() { Shutdown(std::chrono::system_clock::now()); }

void GrpcServer::Shutdown(std::chrono::system_clock::time_point deadline) {
  if (shut_down_ || !server_) return;
  shut_down_ = true;
  server_->Shutdown(deadline);
  server_->Wait();
}

}  // namespace seekmap::rpc
