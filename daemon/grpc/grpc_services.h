#ifndef SEEKMAP_DAEMON_GRPC_GRPC_SERVICES_H_
#define SEEKMAP_DAEMON_GRPC_GRPC_SERVICES_H_

#include "absl/status/status.h"
#include "daemon/service/map_service.h"
#include "daemon/service/object_service.h"
#include "daemon/service/robot_service.h"
#include "daemon/service/room_service.h"
#include "daemon/service/search_service.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/support/status.h"
#include "seekmap/v1/map_service.grpc.pb.h"
#include "seekmap/v1/object_service.grpc.pb.h"
#include "seekmap/v1/robot_service.grpc.pb.h"
#include "seekmap/v1/room_service.grpc.pb.h"
#include "seekmap/v1/search_service.grpc.pb.h"

namespace seekmap::rpc {

// absl::Status and grpc::Status share their code numbering.
grpc::Status ToGrpc(const absl::Status& status);

// Thin gRPC adapters: each method forwards to its service (daemon/service)
// and translates the status.
class RobotServiceImpl final : public v1::RobotService::Service {
 public:
  explicit RobotServiceImpl(service::RobotService* service) : service_(service) {}
  grpc::Status GetStatus(grpc::ServerContext*, const v1::GetStatusRequest* req,
                         v1::GetStatusResponse* resp) override {
    return ToGrpc(service_->GetStatus(*req, resp));
  }
  grpc::Status StreamPose(grpc::ServerContext* ctx, const v1::StreamPoseRequest* req,
                          grpc::ServerWriter<v1::PoseUpdate>* writer) override {
    return ToGrpc(service_->StreamPose(
        *req, [writer](const v1::PoseUpdate& u) { return writer->Write(u); },
        [ctx] { return ctx->IsCancelled(); }));
  }

 private:
  service::RobotService* service_;
};

class RoomServiceImpl final : public v1::RoomService::Service {
 public:
  explicit RoomServiceImpl(service::RoomService* service) : service_(service) {}
  grpc::Status ListRooms(grpc::ServerContext*, const v1::ListRoomsRequest* req,
                         v1::ListRoomsResponse* resp) override {
    return ToGrpc(service_->ListRooms(*req, resp));
  }
  grpc::Status LabelRoom(grpc::ServerContext*, const v1::LabelRoomRequest* req,
                         v1::Room* resp) override {
    return ToGrpc(service_->LabelRoom(*req, resp));
  }
  grpc::Status ClearLabel(grpc::ServerContext*, const v1::ClearLabelRequest* req,
                          v1::Room* resp) override {
    return ToGrpc(service_->ClearLabel(*req, resp));
  }
  grpc::Status GetNavGraph(grpc::ServerContext*, const v1::GetNavGraphRequest* req,
                           v1::NavGraph* resp) override {
    return ToGrpc(service_->GetNavGraph(*req, resp));
  }
  grpc::Status RoomAt(grpc::ServerContext*, const v1::RoomAtRequest* req, v1::Room* resp) override {
    return ToGrpc(service_->RoomAt(*req, resp));
  }
  grpc::Status AddPlace(grpc::ServerContext*, const v1::AddPlaceRequest* req,
                        v1::Place* resp) override {
    return ToGrpc(service_->AddPlace(*req, resp));
  }

 private:
  service::RoomService* service_;
};

class ObjectServiceImpl final : public v1::ObjectService::Service {
 public:
  explicit ObjectServiceImpl(service::ObjectService* service) : service_(service) {}
  grpc::Status TeachObject(grpc::ServerContext*, const v1::TeachObjectRequest* req,
                           v1::TeachObjectResponse* resp) override {
    return ToGrpc(service_->TeachObject(*req, resp));
  }
  grpc::Status DetectObjects(grpc::ServerContext*, const v1::DetectObjectsRequest* req,
                             v1::DetectObjectsResponse* resp) override {
    return ToGrpc(service_->DetectObjects(*req, resp));
  }
  grpc::Status ListObjects(grpc::ServerContext*, const v1::ListObjectsRequest* req,
                           v1::ListObjectsResponse* resp) override {
    return ToGrpc(service_->ListObjects(*req, resp));
  }
  grpc::Status GetObject(grpc::ServerContext*, const v1::GetObjectRequest* req,
                         v1::Object* resp) override {
    return ToGrpc(service_->GetObject(*req, resp));
  }
  grpc::Status RenameObject(grpc::ServerContext*, const v1::RenameObjectRequest* req,
                            v1::Object* resp) override {
    return ToGrpc(service_->RenameObject(*req, resp));
  }
  grpc::Status DeleteObject(grpc::ServerContext*, const v1::DeleteObjectRequest* req,
                            v1::DeleteObjectResponse* resp) override {
    return ToGrpc(service_->DeleteObject(*req, resp));
  }

 private:
  service::ObjectService* service_;
};

class MapServiceImpl final : public v1::MapService::Service {
 public:
  explicit MapServiceImpl(service::MapService* service) : service_(service) {}
  grpc::Status ListMaps(grpc::ServerContext*, const v1::ListMapsRequest* req,
                        v1::ListMapsResponse* resp) override {
    return ToGrpc(service_->ListMaps(*req, resp));
  }
  grpc::Status SaveMap(grpc::ServerContext*, const v1::SaveMapRequest* req,
                       v1::MapInfo* resp) override {
    return ToGrpc(service_->SaveMap(*req, resp));
  }
  grpc::Status LoadMap(grpc::ServerContext*, const v1::LoadMapRequest* req,
                       v1::MapInfo* resp) override {
    return ToGrpc(service_->LoadMap(*req, resp));
  }
  grpc::Status NewMap(grpc::ServerContext*, const v1::NewMapRequest* req,
                      v1::MapInfo* resp) override {
    return ToGrpc(service_->NewMap(*req, resp));
  }
  grpc::Status DeleteMap(grpc::ServerContext*, const v1::DeleteMapRequest* req,
                         v1::DeleteMapResponse* resp) override {
    return ToGrpc(service_->DeleteMap(*req, resp));
  }
  grpc::Status GetTrajectory(grpc::ServerContext*, const v1::GetTrajectoryRequest* req,
                             v1::GetTrajectoryResponse* resp) override {
    return ToGrpc(service_->GetTrajectory(*req, resp));
  }
  grpc::Status GetMap(grpc::ServerContext*, const v1::GetMapRequest* req,
                      v1::GetMapResponse* resp) override {
    return ToGrpc(service_->GetMap(*req, resp));
  }
  grpc::Status ExportMap(grpc::ServerContext*, const v1::ExportMapRequest* req,
                         v1::ExportMapResponse* resp) override {
    return ToGrpc(service_->ExportMap(*req, resp));
  }

 private:
  service::MapService* service_;
};

class SearchServiceImpl final : public v1::SearchService::Service {
 public:
  explicit SearchServiceImpl(service::SearchService* service) : service_(service) {}
  grpc::Status StartSearch(grpc::ServerContext*, const v1::StartSearchRequest* req,
                           v1::Search* resp) override {
    return ToGrpc(service_->StartSearch(*req, resp));
  }
  grpc::Status GetSearch(grpc::ServerContext*, const v1::GetSearchRequest* req,
                         v1::Search* resp) override {
    return ToGrpc(service_->GetSearch(*req, resp));
  }
  grpc::Status WatchSearch(grpc::ServerContext* ctx, const v1::WatchSearchRequest* req,
                           grpc::ServerWriter<v1::Search>* writer) override {
    return ToGrpc(service_->WatchSearch(
        *req, [writer](const v1::Search& s) { return writer->Write(s); },
        [ctx] { return ctx->IsCancelled(); }));
  }
  grpc::Status CancelSearch(grpc::ServerContext*, const v1::CancelSearchRequest* req,
                            v1::Search* resp) override {
    return ToGrpc(service_->CancelSearch(*req, resp));
  }
  grpc::Status WhereIs(grpc::ServerContext*, const v1::WhereIsRequest* req,
                       v1::ObjectPlace* resp) override {
    return ToGrpc(service_->WhereIs(*req, resp));
  }
  grpc::Status ListRoomObjects(grpc::ServerContext*, const v1::ListRoomObjectsRequest* req,
                               v1::ListRoomObjectsResponse* resp) override {
    return ToGrpc(service_->ListRoomObjects(*req, resp));
  }
  grpc::Status FetchGoal(grpc::ServerContext*, const v1::FetchGoalRequest* req,
                         v1::FetchGoalResponse* resp) override {
    return ToGrpc(service_->FetchGoal(*req, resp));
  }

 private:
  service::SearchService* service_;
};

// grpc.health.v1.Health: SERVING while RobotService::Serving(). Known service
// names: "" (the server) and the five seekmap.v1 services.
class HealthServiceImpl final : public grpc::health::v1::Health::Service {
 public:
  explicit HealthServiceImpl(service::RobotService* robot) : robot_(robot) {}
  grpc::Status Check(grpc::ServerContext*, const grpc::health::v1::HealthCheckRequest* req,
                     grpc::health::v1::HealthCheckResponse* resp) override;
  grpc::Status Watch(grpc::ServerContext* ctx, const grpc::health::v1::HealthCheckRequest* req,
                     grpc::ServerWriter<grpc::health::v1::HealthCheckResponse>* writer) override;

 private:
  service::RobotService* robot_;
};

}  // namespace seekmap::rpc

#endif  // SEEKMAP_DAEMON_GRPC_GRPC_SERVICES_H_
