#ifndef SEEKMAP_DAEMON_GRPC_GRPC_SERVER_H_
#define SEEKMAP_DAEMON_GRPC_GRPC_SERVER_H_

#include <chrono>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "daemon/grpc/grpc_services.h"
#include "grpcpp/server.h"

namespace seekmap::rpc {

// The services a server adapts (owned by the caller, outliving the server).
struct Services {
  service::RobotService* robot = nullptr;
  service::RoomService* rooms = nullptr;
  service::ObjectService* objects = nullptr;
  service::MapService* maps = nullptr;
  service::SearchService* search = nullptr;
};

// The gRPC server: the five seekmap.v1 services, grpc.health.v1 and server
// reflection on one listening address.
class GrpcServer {
 public:
  struct Options {
    // "HOST:PORT" (port 0: pick a free one) or "unix:/path".
    std::string listen = "127.0.0.1:50051";
    int max_request_bytes = 16 << 20;
    int max_response_bytes = 64 << 20;
  };

  // Unavailable naming the address when it cannot listen there.
  static absl::StatusOr<std::unique_ptr<GrpcServer>> Start(const Options& options,
                                                           const Services& services);
  ~GrpcServer();

  // The address with the bound port.
  const std::string& address() const { return address_; }
  // Stops accepting, lets calls in flight finish until `deadline`, cancels
  // the rest and waits for them. Idempotent.
  void Shutdown(std::chrono::system_clock::time_point deadline);

 private:
  GrpcServer() = default;

  std::unique_ptr<RobotServiceImpl> robot_;
  std::unique_ptr<RoomServiceImpl> rooms_;
  std::unique_ptr<ObjectServiceImpl> objects_;
  std::unique_ptr<MapServiceImpl> maps_;
  std::unique_ptr<SearchServiceImpl> search_;
  std::unique_ptr<HealthServiceImpl> health_;
  std::unique_ptr<grpc::Server> server_;
  std::string address_;
  bool shut_down_ = false;
};

}  // namespace seekmap::rpc

#endif  // SEEKMAP_DAEMON_GRPC_GRPC_SERVER_H_
