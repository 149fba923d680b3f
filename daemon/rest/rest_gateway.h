#ifndef SEEKMAP_DAEMON_REST_REST_GATEWAY_H_
#define SEEKMAP_DAEMON_REST_REST_GATEWAY_H_

#include <memory>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "daemon/grpc/grpc_server.h"

namespace httplib {
class Server;
}

namespace seekmap::rest {

// REST/JSON mirror of the gRPC API on its own port, calling the same
// services (daemon/service), with protobuf's JSON mapping for bodies (lowerCamelCase
// field names; proto names are accepted on input). Errors come back as
// {"code": <grpc code>, "status": "NOT_FOUND", "message": "..."} with the
// HTTP status Google's API guidelines give that code (400, 404, 409, 413,
// 503, ...). Routes are listed in RestGateway::Start and clients/scripts/README.md.
//
// Served by cpp-httplib (Debian libcpp-httplib-dev): maintained, a small
// blocking thread-pool server that fits a handful of UI clients, with a
// request-size limit (413) and clean stop.
class RestGateway {
 public:
  struct Options {
    size_t threads = 4;
    size_t max_request_bytes = 16 << 20;
  };

  RestGateway(const rpc::Services& services, Options options);
  RestGateway(const RestGateway&) = delete;
  RestGateway& operator=(const RestGateway&) = delete;
  ~RestGateway();

  // Binds `address` ("HOST:PORT", port 0 = any) and serves on a thread of
  // its own. Returns the bound port.
  absl::StatusOr<int> Start(const std::string& address);
  // Stops accepting, lets requests in progress finish, joins the threads.
  void Stop();

 private:
  void RegisterRoutes();

  rpc::Services services_;
  Options options_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
};

}  // namespace seekmap::rest

#endif  // SEEKMAP_DAEMON_REST_REST_GATEWAY_H_
