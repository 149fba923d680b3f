#ifndef SEEKMAP_DAEMON_APP_DAEMON_H_
#define SEEKMAP_DAEMON_APP_DAEMON_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "daemon/grpc/grpc_server.h"
#include "daemon/rest/rest_gateway.h"
#include "daemon/runtime/runtime.h"
#include "daemon/service/context.h"
#include "daemon/service/map_service.h"
#include "daemon/service/object_service.h"
#include "daemon/service/robot_service.h"
#include "daemon/service/room_service.h"
#include "daemon/service/search_service.h"
#include "daemon/store/store.h"
#include "seekmap/v1/daemon_config.pb.h"

namespace seekmap::daemon {

// seekmapd's parts wired together: the store, the runtime (devices, loops,
// workers), the services and the gRPC and REST servers that adapt them.
//
// Thread-safety: Create, Start and Shutdown from the main thread only; the
// accessors from any thread.
class Daemon {
 public:
  // Opens the store, restores the active map, makes the configured source's
  // devices and configures them. Nothing runs or is served yet.
  static absl::StatusOr<std::unique_ptr<Daemon>> Create(const v1::DaemonConfig& config,
                                                        std::string version);
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;
  ~Daemon();

  // Activates the devices, starts the loops and both servers.
  absl::Status Start();
  // Stops accepting, gives in-flight calls shutdown_grace_ms, stops the
  // runtime (the base stops) and closes the store. Idempotent. Returns false
  // when a loop was stuck and had to be abandoned: the caller must then
  // leave the process with _Exit, without running destructors the stuck
  // thread may still use.
  bool Shutdown();

  // The address gRPC is bound to (port resolved) and the REST port (0 when off).
  const std::string& grpc_address() const { return grpc_address_; }
  int rest_port() const { return rest_port_; }
  bool Healthy() const { return robot_->Serving(); }
  // One line for systemd's STATUS= and the log.
  std::string StatusLine() const;
  // For the start-up log: what the source is ("simulating the built-in flat at 1x").
  const std::string& source_summary() const { return source_summary_; }

 private:
  explicit Daemon(const v1::DaemonConfig& config) : config_(config) {}

  v1::DaemonConfig config_;
  std::string source_summary_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<runtime::Runtime> runtime_;
  service::ServiceContext context_;
  std::unique_ptr<service::RobotService> robot_;
  std::unique_ptr<service::RoomService> rooms_;
  std::unique_ptr<service::ObjectService> objects_;
  std::unique_ptr<service::MapService> maps_;
  std::unique_ptr<service::SearchService> search_;
  std::unique_ptr<service::SearchRecorder> recorder_;
  std::unique_ptr<rpc::GrpcServer> grpc_server_;
  std::unique_ptr<rest::RestGateway> rest_;
  std::string grpc_address_;
  int rest_port_ = 0;
  bool shut_down_ = false;
  bool clean_stop_ = true;
};

}  // namespace seekmap::daemon

#endif  // SEEKMAP_DAEMON_APP_DAEMON_H_
