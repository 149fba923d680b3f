#ifndef SEEKMAP_DAEMON_API_H_
#define SEEKMAP_DAEMON_API_H_

#include <atomic>
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "daemon/mapping.h"
#include "daemon/object_pipeline.h"
#include "daemon/periodic_loop.h"
#include "daemon/sensor_intake.h"
#include "daemon/store/store.h"
#include "grpcpp/support/status.h"
#include "seekmap/v1/map_service.pb.h"
#include "seekmap/v1/object_service.pb.h"
#include "seekmap/v1/robot_service.pb.h"
#include "seekmap/v1/room_service.pb.h"

namespace seekmap::daemon {

// The transport-neutral request handlers behind both the gRPC services and
// the REST mirror: validate, convert, hand to the store or to the owning
// real-time loop, convert back. Every method is noexcept: any exception is
// turned into INTERNAL. Errors name the request field they are about.
//
// Thread-safety: every method may be called from any number of API threads.
class SeekmapApi {
 public:
  struct Deps {
    store::Store* store = nullptr;
    Mapping* mapping = nullptr;
    SensorIntake* intake = nullptr;
    // Current stats of every real-time loop.
    std::function<std::vector<LoopStats>()> loops;
    std::string version;
    std::chrono::steady_clock::time_point started_steady;
    std::chrono::system_clock::time_point started_wall;
    std::chrono::milliseconds command_timeout{2000};
    // Largest mapping state a SaveMap may store, bytes.
    uint64_t max_map_bytes = 0;
    ObjectPipelineOptions objects;
  };

  explicit SeekmapApi(Deps deps);

  grpc::Status GetStatus(const v1::GetStatusRequest& req, v1::GetStatusResponse* resp) noexcept;

  grpc::Status ListRooms(const v1::ListRoomsRequest& req, v1::ListRoomsResponse* resp) noexcept;
  grpc::Status LabelRoom(const v1::LabelRoomRequest& req, v1::Room* resp) noexcept;
  grpc::Status ClearLabel(const v1::ClearLabelRequest& req, v1::Room* resp) noexcept;
  grpc::Status GetNavGraph(const v1::GetNavGraphRequest& req, v1::NavGraph* resp) noexcept;
  grpc::Status RoomAt(const v1::RoomAtRequest& req, v1::Room* resp) noexcept;
  grpc::Status AddPlace(const v1::AddPlaceRequest& req, v1::Place* resp) noexcept;
  grpc::Status GetMap(const v1::GetMapRequest& req, v1::GetMapResponse* resp) noexcept;
  grpc::Status ExportMap(const v1::ExportMapRequest& req, v1::ExportMapResponse* resp) noexcept;

  grpc::Status TeachObject(const v1::TeachObjectRequest& req,
                           v1::TeachObjectResponse* resp) noexcept;
  grpc::Status DetectObjects(const v1::DetectObjectsRequest& req,
                             v1::DetectObjectsResponse* resp) noexcept;
  grpc::Status ListObjects(const v1::ListObjectsRequest& req,
                           v1::ListObjectsResponse* resp) noexcept;
  grpc::Status GetObject(const v1::GetObjectRequest& req, v1::Object* resp) noexcept;
  grpc::Status RenameObject(const v1::RenameObjectRequest& req, v1::Object* resp) noexcept;
  grpc::Status DeleteObject(const v1::DeleteObjectRequest& req,
                            v1::DeleteObjectResponse* resp) noexcept;

  grpc::Status ListMaps(const v1::ListMapsRequest& req, v1::ListMapsResponse* resp) noexcept;
  grpc::Status SaveMap(const v1::SaveMapRequest& req, v1::MapInfo* resp) noexcept;
  grpc::Status LoadMap(const v1::LoadMapRequest& req, v1::MapInfo* resp) noexcept;
  grpc::Status NewMap(const v1::NewMapRequest& req, v1::MapInfo* resp) noexcept;
  grpc::Status DeleteMap(const v1::DeleteMapRequest& req, v1::DeleteMapResponse* resp) noexcept;
  grpc::Status GetTrajectory(const v1::GetTrajectoryRequest& req,
                             v1::GetTrajectoryResponse* resp) noexcept;

  // Server stream: calls `write` with each PoseUpdate until `write` returns
  // false (client gone), `cancelled` returns true, or the daemon shuts down.
  // Blocks the calling API thread for the stream's life.
  grpc::Status StreamPose(const v1::StreamPoseRequest& req,
                          const std::function<bool(const v1::PoseUpdate&)>& write,
                          const std::function<bool()>& cancelled) noexcept;

  // True while every real-time loop is healthy and the daemon is not
  // shutting down (the gRPC health service and the REST /v1/health use it).
  bool Serving() const noexcept;
  // Called once at shutdown: health turns NOT_SERVING.
  void SetShuttingDown() noexcept { shutting_down_.store(true); }
  bool shutting_down() const noexcept { return shutting_down_.load(); }

 private:
  Deps deps_;
  std::atomic<bool> shutting_down_{false};
  // Serialises SaveMap/LoadMap/DeleteMap so that the active map and the
  // mapping state change together.
  absl::Mutex maps_mu_;
};

// absl::Status and grpc::Status share their code numbering.
grpc::Status ToGrpc(const absl::Status& status);

}  // namespace seekmap::daemon

#endif  // SEEKMAP_DAEMON_API_H_
