#ifndef SEEKMAP_DAEMON_SERVICE_ROOM_SERVICE_H_
#define SEEKMAP_DAEMON_SERVICE_ROOM_SERVICE_H_

#include "absl/status/status.h"
#include "daemon/service/context.h"
#include "seekmap/v1/room_service.pb.h"

namespace seekmap::service {

// seekmap.v1.RoomService: the rooms of the active map as the latest map
// products segment it, their labels (stored at once), the navigation graph
// and named places.
class RoomService {
 public:
  explicit RoomService(ServiceContext* context) : ctx_(context) {}

  absl::Status ListRooms(const v1::ListRoomsRequest& req, v1::ListRoomsResponse* resp) noexcept;
  absl::Status LabelRoom(const v1::LabelRoomRequest& req, v1::Room* resp) noexcept;
  absl::Status ClearLabel(const v1::ClearLabelRequest& req, v1::Room* resp) noexcept;
  absl::Status GetNavGraph(const v1::GetNavGraphRequest& req, v1::NavGraph* resp) noexcept;
  absl::Status RoomAt(const v1::RoomAtRequest& req, v1::Room* resp) noexcept;
  absl::Status AddPlace(const v1::AddPlaceRequest& req, v1::Place* resp) noexcept;

 private:
  // The room the robot is in now, as the products segment the map.
  navgraph::RoomId RobotRoom(const runtime::MapProducts& products) const;

  ServiceContext* ctx_;
};

}  // namespace seekmap::service

#endif  // SEEKMAP_DAEMON_SERVICE_ROOM_SERVICE_H_
