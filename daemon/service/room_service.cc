#include "daemon/service/room_service.h"

#include <algorithm>
#include <optional>
#include <vector>

#include "core/common/status_macros.h"
#include "daemon/convert/api.h"
#include "daemon/service/validate.h"

namespace seekmap::service {
namespace {

std::string LabelOf(const std::vector<store::RoomLabel>& labels, uint64_t room_id) {
  for (const auto& l : labels) {
    if (l.room_id == room_id) return l.label;
  }
  return "";
}

}  // namespace

navgraph::RoomId RoomService::RobotRoom(const runtime::MapProducts& products) const {
  const auto mapping = ctx_->mapper().status();
  return products.RoomOf(mapping->current_node, mapping->current_room, mapping->pose.x,
                         mapping->pose.y);
}

absl::Status RoomService::ListRooms(const v1::ListRoomsRequest&,
                                    v1::ListRoomsResponse* resp) noexcept {
  return Guard("ListRooms", [&]() -> absl::Status {
    SEEKMAP_ASSIGN_OR_RETURN(const auto active, ctx_->store->ListActiveRoomLabels());
    resp->set_map(active.first.name);
    const auto products = ctx_->mapper().products();
    const navgraph::RoomId robot_room = RobotRoom(*products);
    std::vector<uint64_t> ids;
    for (navgraph::RoomId r : products->RoomIds()) ids.push_back(static_cast<uint64_t>(r.value));
    // Labelled rooms the current segmentation does not have are listed too
    // (mapped = false), so that no label is silently lost.
    for (const auto& l : active.second) ids.push_back(l.room_id);
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    SEEKMAP_ASSIGN_OR_RETURN(const auto places, ctx_->store->ListObjectPlaces(active.first.id));
    for (uint64_t id : ids) {
      v1::Room* room = resp->add_rooms();
      convert::ToRoom(id, LabelOf(active.second, id), *products, robot_room, room);
      for (const store::ObjectPlaceRecord& p : places) {  // sorted by name
        if (p.room_id == id) room->add_object_names(p.name);
      }
    }
    return absl::OkStatus();
  });
}

absl::Status RoomService::LabelRoom(const v1::LabelRoomRequest& req, v1::Room* resp) noexcept {
  return Guard("LabelRoom", [&]() -> absl::Status {
    std::string name;
    SEEKMAP_RETURN_IF_ERROR(Validate(req, &name));
    const auto products = ctx_->mapper().products();
    const navgraph::RoomId robot_room = RobotRoom(*products);
    uint64_t room_id = req.room_id();
    if (req.current_room()) {
      if (!robot_room.valid()) {
        return absl::FailedPreconditionError("current_room: the robot is in no known room yet");
      }
      room_id = static_cast<uint64_t>(robot_room.value);
    }
    SEEKMAP_ASSIGN_OR_RETURN(const auto active, ctx_->store->ListActiveRoomLabels());
    const bool labelled =
        std::any_of(active.second.begin(), active.second.end(),
                    [&](const store::RoomLabel& l) { return l.room_id == room_id; });
    if (!runtime::MayLabel(*products, room_id, labelled)) {
      return absl::NotFoundError(absl::StrCat("room_id: no room ", room_id, " in the active map"));
    }
    SEEKMAP_RETURN_IF_ERROR(ctx_->store->SetActiveRoomLabel(room_id, name).status());
    convert::ToRoom(room_id, name, *products, robot_room, resp);
    return absl::OkStatus();
  });
}

absl::Status RoomService::ClearLabel(const v1::ClearLabelRequest& req, v1::Room* resp) noexcept {
  return Guard("ClearLabel", [&]() -> absl::Status {
    SEEKMAP_RETURN_IF_ERROR(Validate(req));
    SEEKMAP_RETURN_IF_ERROR(ctx_->store->ClearActiveRoomLabel(req.room_id()).status());
    const auto products = ctx_->mapper().products();
    convert::ToRoom(req.room_id(), "", *products, RobotRoom(*products), resp);
    return absl::OkStatus();
  });
}

absl::Status RoomService::GetNavGraph(const v1::GetNavGraphRequest&, v1::NavGraph* resp) noexcept {
  return Guard("GetNavGraph", [&]() -> absl::Status {
    SEEKMAP_ASSIGN_OR_RETURN(const store::MapRecord active, ctx_->store->ActiveMap());
    resp->set_map(active.name);
    convert::ToNavGraph(*ctx_->mapper().products(), resp);
    return absl::OkStatus();
  });
}

absl::Status RoomService::RoomAt(const v1::RoomAtRequest& req, v1::Room* resp) noexcept {
  return Guard("RoomAt", [&]() -> absl::Status {
    SEEKMAP_RETURN_IF_ERROR(Validate(req));
    const auto products = ctx_->mapper().products();
    const navgraph::RoomId room = products->areas.RoomAt(req.x_m(), req.y_m());
    if (!room.valid() || room.value == 0) {
      return absl::NotFoundError(absl::StrCat("no room at (", req.x_m(), ", ", req.y_m(), ")"));
    }
    SEEKMAP_ASSIGN_OR_RETURN(const auto active, ctx_->store->ListActiveRoomLabels());
    const uint64_t id = static_cast<uint64_t>(room.value);
    convert::ToRoom(id, LabelOf(active.second, id), *products, RobotRoom(*products), resp);
    return absl::OkStatus();
  });
}

absl::Status RoomService::AddPlace(const v1::AddPlaceRequest& req, v1::Place* resp) noexcept {
  return Guard("AddPlace", [&]() -> absl::Status {
    std::string name;
    SEEKMAP_RETURN_IF_ERROR(Validate(req, &name));
    std::optional<Rigid2> pose;
    if (req.has_pose()) pose = convert::FromProto(req.pose());
    // The graph is the mapping loop's: the place is added there.
    auto added = ctx_->mapper().commands().Post<v1::Place>(
        [name, pose](runtime::Mapper& mapper) -> absl::StatusOr<v1::Place> {
          runtime::MappingState& s = mapper.state();
          const Rigid2 at = pose.value_or(Rigid2{s.pose.x, s.pose.y, s.pose.theta});
          const navgraph::NodeId node = s.nav->AddPlace(name, at);
          v1::Place place;
          place.set_name(name);
          convert::ToProto(at, place.mutable_pose());
          place.set_node_id(static_cast<uint64_t>(node.value));
          const navgraph::RoomId room = s.nav->rooms().RoomOfNode(node);
          place.set_room_id(room.valid() ? static_cast<uint64_t>(room.value) : 0);
          return place;
        });
    SEEKMAP_ASSIGN_OR_RETURN(*resp, runtime::Await(added, ctx_->command_timeout, "mapping"));
    // The room as the products segment the map (the place's node is newer
    // than them, or moved: by its point and the mapping thread's room).
    const navgraph::RoomId graph_room =
        resp->room_id() != 0 ? navgraph::RoomId(static_cast<int32_t>(resp->room_id()))
                             : navgraph::RoomId();
    const navgraph::RoomId room = ctx_->mapper().products()->RoomOf(
        navgraph::NodeId(), graph_room, resp->pose().x_m(), resp->pose().y_m());
    resp->set_room_id(room.valid() ? static_cast<uint64_t>(room.value) : 0);
    return absl::OkStatus();
  });
}

}  // namespace seekmap::service
