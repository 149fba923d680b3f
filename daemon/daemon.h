#ifndef SEEKMAP_DAEMON_DAEMON_H_
#define SEEKMAP_DAEMON_DAEMON_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "daemon/api.h"
#include "daemon/grpc_services.h"
#include "daemon/mapping.h"
#include "daemon/message_queue.h"
#include "daemon/periodic_loop.h"
#include "daemon/rest_gateway.h"
#include "daemon/sensor_intake.h"
#include "daemon/serial_worker.h"
#include "daemon/store/store.h"
#include "grpcpp/server.h"
#include "seekmap/v1/daemon_config.pb.h"

namespace seekmap::daemon {

// seekmapd's parts wired together: the store, the real-time loops (sensor
// intake, mapping), the API handlers and the gRPC and REST servers.
//
// Thread-safety: Create, Start and Shutdown from the main thread only; the
// accessors from any thread.
class Daemon {
 public:
  // Opens the store, restores the active map into the mapping state and
  // opens the sensor source. Nothing is served yet.
  static absl::StatusOr<std::unique_ptr<Daemon>> Create(const v1::DaemonConfig& config,
                                                        std::string version);
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;
  ~Daemon();

  // Starts the loops and both servers.
  absl::Status Start();
  // Stops accepting, gives in-flight calls shutdown_grace_ms, stops the
  // loops and closes the store. Idempotent. Returns false when a loop was
  // stuck and had to be abandoned: the caller must then leave the process
  // with _Exit, without running destructors the stuck thread may still use.
  bool Shutdown();

  // The address gRPC is bound to (port resolved) and the REST port (0 when off).
  const std::string& grpc_address() const { return grpc_address_; }
  int rest_port() const { return rest_port_; }
  bool Healthy() const { return api_->Serving(); }
  // One line for systemd's STATUS= and the log.
  std::string StatusLine() const;
  // Names of loops that are not healthy now (empty when all are).
  std::vector<std::string> UnhealthyLoops() const;

 private:
  Daemon(const v1::DaemonConfig& config, std::string version);
  std::vector<LoopStats> LoopStatsNow() const;

  v1::DaemonConfig config_;
  std::string version_;
  std::unique_ptr<store::Store> store_;
  MessageQueue queue_{4096};
  std::unique_ptr<SensorIntake> intake_;
  std::unique_ptr<Mapping> mapping_;
  // Global SLAM's worker. Declared after mapping_: destroyed first, so no
  // task outlives the MapBuilder it works on.
  std::unique_ptr<SerialWorker> slam_worker_;
  // Renders the occupancy grid and room areas off the loops (map products).
  std::unique_ptr<SerialWorker> products_worker_;
  std::vector<std::unique_ptr<PeriodicLoop>> loops_;
  std::unique_ptr<SeekmapApi> api_;
  std::unique_ptr<RobotServiceImpl> robot_service_;
  std::unique_ptr<RoomServiceImpl> room_service_;
  std::unique_ptr<ObjectServiceImpl> object_service_;
  std::unique_ptr<MapServiceImpl> map_service_;
  std::unique_ptr<HealthServiceImpl> health_service_;
  std::unique_ptr<grpc::Server> grpc_server_;
  std::unique_ptr<RestGateway> rest_;
  std::string grpc_address_;
  int rest_port_ = 0;
  bool started_ = false;
  bool shut_down_ = false;
  bool clean_stop_ = true;
};

}  // namespace seekmap::daemon

#endif  // SEEKMAP_DAEMON_DAEMON_H_
