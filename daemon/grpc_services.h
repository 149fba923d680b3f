#ifndef SEEKMAP_DAEMON_GRPC_SERVICES_H_
#define SEEKMAP_DAEMON_GRPC_SERVICES_H_

#include "daemon/api.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "seekmap/v1/map_service.grpc.pb.h"
#include "seekmap/v1/object_service.grpc.pb.h"
#include "seekmap/v1/robot_service.grpc.pb.h"
#include "seekmap/v1/room_service.grpc.pb.h"

namespace seekmap::daemon {

// Thin gRPC adapters: each method forwards to SeekmapApi.
class RobotServiceImpl final : public v1::RobotService::Service {
 public:
  explicit RobotServiceImpl(SeekmapApi* api) : api_(api) {}
  grpc::Status GetStatus(grpc::ServerContext*, const v1::GetStatusRequest* req,
                         v1::GetStatusResponse* resp) override {
    return api_->GetStatus(*req, resp);
  }
  grpc::Status StreamPose(grpc::ServerContext* ctx, const v1::StreamPoseRequest* req,
                          grpc::ServerWriter<v1::PoseUpdate>* writer) override {
    return api_->StreamPose(
        *req, [writer](const v1::PoseUpdate& u) { return writer->Write(u); },
        [ctx] { return ctx->IsCancelled(); });
  }

 private:
  SeekmapApi* api_;
};

class RoomServiceImpl final : public v1::RoomService::Service {
 public:
  explicit RoomServiceImpl(SeekmapApi* api) : api_(api) {}
  grpc::Status ListRooms(grpc::ServerContext*, const v1::ListRoomsRequest* req,
                         v1::ListRoomsResponse* resp) override {
    return api_->ListRooms(*req, resp);
  }
  grpc::Status LabelRoom(grpc::ServerContext*, const v1::LabelRoomRequest* req,
                         v1::Room* resp) override {
    return api_->LabelRoom(*req, resp);
  }
  grpc::Status ClearLabel(grpc::ServerContext*, const v1::ClearLabelRequest* req,
                          v1::Room* resp) override {
    return api_->ClearLabel(*req, resp);
  }
  grpc::Status GetNavGraph(grpc::ServerContext*, const v1::GetNavGraphRequest* req,
                           v1::NavGraph* resp) override {
    return api_->GetNavGraph(*req, resp);
  }
  grpc::Status RoomAt(grpc::ServerContext*, const v1::RoomAtRequest* req, v1::Room* resp) override {
    return api_->RoomAt(*req, resp);
  }
  grpc::Status AddPlace(grpc::ServerContext*, const v1::AddPlaceRequest* req,
                        v1::Place* resp) override {
    return api_->AddPlace(*req, resp);
  }

 private:
  SeekmapApi* api_;
};

class ObjectServiceImpl final : public v1::ObjectService::Service {
 public:
  explicit ObjectServiceImpl(SeekmapApi* api) : api_(api) {}
  grpc::Status TeachObject(grpc::ServerContext*, const v1::TeachObjectRequest* req,
                           v1::TeachObjectResponse* resp) override {
    return api_->TeachObject(*req, resp);
  }
  grpc::Status DetectObjects(grpc::ServerContext*, const v1::DetectObjectsRequest* req,
                             v1::DetectObjectsResponse* resp) override {
    return api_->DetectObjects(*req, resp);
  }
  grpc::Status ListObjects(grpc::ServerContext*, const v1::ListObjectsRequest* req,
                           v1::ListObjectsResponse* resp) override {
    return api_->ListObjects(*req, resp);
  }
  grpc::Status GetObject(grpc::ServerContext*, const v1::GetObjectRequest* req,
                         v1::Object* resp) override {
    return api_->GetObject(*req, resp);
  }
  grpc::Status RenameObject(grpc::ServerContext*, const v1::RenameObjectRequest* req,
                            v1::Object* resp) override {
    return api_->RenameObject(*req, resp);
  }
  grpc::Status DeleteObject(grpc::ServerContext*, const v1::DeleteObjectRequest* req,
                            v1::DeleteObjectResponse* resp) override {
    return api_->DeleteObject(*req, resp);
  }

 private:
  SeekmapApi* api_;
};

class MapServiceImpl final : public v1::MapService::Service {
 public:
  explicit MapServiceImpl(SeekmapApi* api) : api_(api) {}
  grpc::Status ListMaps(grpc::ServerContext*, const v1::ListMapsRequest* req,
                        v1::ListMapsResponse* resp) override {
    return api_->ListMaps(*req, resp);
  }
  grpc::Status SaveMap(grpc::ServerContext*, const v1::SaveMapRequest* req,
                       v1::MapInfo* resp) override {
    return api_->SaveMap(*req, resp);
  }
  grpc::Status LoadMap(grpc::ServerContext*, const v1::LoadMapRequest* req,
                       v1::MapInfo* resp) override {
    return api_->LoadMap(*req, resp);
  }
  grpc::Status NewMap(grpc::ServerContext*, const v1::NewMapRequest* req,
                      v1::MapInfo* resp) override {
    return api_->NewMap(*req, resp);
  }
  grpc::Status DeleteMap(grpc::ServerContext*, const v1::DeleteMapRequest* req,
                         v1::DeleteMapResponse* resp) override {
    return api_->DeleteMap(*req, resp);
  }
  grpc::Status GetTrajectory(grpc::ServerContext*, const v1::GetTrajectoryRequest* req,
                             v1::GetTrajectoryResponse* resp) override {
    return api_->GetTrajectory(*req, resp);
  }
  grpc::Status GetMap(grpc::ServerContext*, const v1::GetMapRequest* req,
                      v1::GetMapResponse* resp) override {
    return api_->GetMap(*req, resp);
  }
  grpc::Status ExportMap(grpc::ServerContext*, const v1::ExportMapRequest* req,
                         v1::ExportMapResponse* resp) override {
    return api_->ExportMap(*req, resp);
  }

 private:
  SeekmapApi* api_;
};

// grpc.health.v1.Health: SERVING while SeekmapApi::Serving(). Known service
// names: "" (the server) and the four seekmap.v1 services.
class HealthServiceImpl final : public grpc::health::v1::Health::Service {
 public:
  explicit HealthServiceImpl(SeekmapApi* api) : api_(api) {}
  grpc::Status Check(grpc::ServerContext*, const grpc::health::v1::HealthCheckRequest* req,
                     grpc::health::v1::HealthCheckResponse* resp) override;
  grpc::Status Watch(grpc::ServerContext* ctx, const grpc::health::v1::HealthCheckRequest* req,
                     grpc::ServerWriter<grpc::health::v1::HealthCheckResponse>* writer) override;

 private:
  SeekmapApi* api_;
};

}  // namespace seekmap::daemon

#endif  // SEEKMAP_DAEMON_GRPC_SERVICES_H_
