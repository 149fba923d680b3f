#include "daemon/api.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/names.h"
#include "core/mapping/map_server.h"
#include "core/navgraph/segment_rooms.h"
#include "daemon/log.h"
#include "opencv2/imgcodecs.hpp"

namespace seekmap::daemon {
namespace {

template <typename F>
grpc::Status Guard(const char* rpc, F&& body) noexcept {
  try {
    return body();
  } catch (const std::exception& e) {
    LogError(absl::StrCat(rpc, ": unexpected exception: ", e.what()));
    return grpc::Status(grpc::StatusCode::INTERNAL,
                        absl::StrCat(rpc, ": internal error: ", e.what()));
  } catch (...) {
    LogError(absl::StrCat(rpc, ": unexpected non-standard exception"));
    return grpc::Status(grpc::StatusCode::INTERNAL, absl::StrCat(rpc, ": internal error"));
  }
}

void SetTime(int64_t unix_us, google::protobuf::Timestamp* ts) {
  ts->set_seconds(unix_us / 1000000);
  ts->set_nanos(static_cast<int32_t>((unix_us % 1000000) * 1000));
}

void ToProto(const store::MapRecord& m, v1::MapInfo* out) {
  out->set_name(m.name);
  SetTime(m.created_at_us, out->mutable_created_at());
  SetTime(m.updated_at_us, out->mutable_updated_at());
  out->set_format_version(m.format_version);
  out->set_size_bytes(m.size_bytes);
  out->set_laser_scans(m.laser_scans);
  out->set_active(m.active);
}

void ToProto(const store::ObjectRecord& o, v1::Object* out) {
  out->set_object_id(o.object_id);
  out->set_name(o.name);
  SetTime(o.created_at_us, out->mutable_created_at());
  out->set_model_version(o.model_version);
  out->set_model_bytes(o.model_bytes);
  out->set_thumbnail_png(o.thumbnail_png);
  out->set_mask_png(o.mask_png);
}

v1::SourceState ToProto(sensors::SourceState s) {
  switch (s) {
    case sensors::SourceState::kIdle:
      return v1::SOURCE_STATE_IDLE;
    case sensors::SourceState::kRunning:
      return v1::SOURCE_STATE_RUNNING;
    case sensors::SourceState::kFinished:
      return v1::SOURCE_STATE_FINISHED;
    case sensors::SourceState::kFailed:
      return v1::SOURCE_STATE_FAILED;
  }
  return v1::SOURCE_STATE_UNSPECIFIED;
}

grpc::Status InvalidArgument(const std::string& message) {
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, message);
}

}  // namespace

grpc::Status ToGrpc(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), std::string(status.message()));
}

SeekmapApi::SeekmapApi(Deps deps) : deps_(std::move(deps)) {}

bool SeekmapApi::Serving() const noexcept {
  if (shutting_down_.load()) return false;
  try {
    for (const auto& loop : deps_.loops()) {
      if (!loop.healthy) return false;
    }
    return true;
  } catch (...) {
    return false;
  }
}

grpc::Status SeekmapApi::GetStatus(const v1::GetStatusRequest&,
                                   v1::GetStatusResponse* resp) noexcept {
  return Guard("GetStatus", [&] {
    resp->set_version(deps_.version);
    const int64_t started_us =
        std::chrono::duration_cast<std::chrono::microseconds>(deps_.started_wall.time_since_epoch())
            .count();
    SetTime(started_us, resp->mutable_started_at());
    resp->set_uptime_s(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - deps_.started_steady)
            .count());
    const auto progress = deps_.intake->Progress();
    v1::SourceStatus* src = resp->mutable_source();
    src->set_kind(progress->kind);
    src->set_description(progress->description);
    src->set_state(ToProto(progress->state));
    src->set_progress(progress->fraction);
    src->set_messages(progress->messages);
    src->set_laser_scans(progress->laser_scans);
    src->set_odometry_readings(progress->odometry_readings);
    src->set_skipped_lines(progress->skipped_lines);
    src->set_speed(progress->speed);
    src->set_log_time_s(progress->log_time_s);
    src->set_log_duration_s(progress->log_duration_s);
    src->set_error(progress->error);
    bool healthy = !shutting_down_.load();
    for (const auto& loop : deps_.loops()) {
      v1::LoopStatus* out = resp->add_loops();
      out->set_name(loop.name);
      out->set_period_us(static_cast<uint64_t>(loop.period.count()));
      out->set_last_latency_us(loop.last_latency_us);
      out->set_max_latency_us(loop.max_latency_us);
      out->set_cycles(loop.cycles);
      out->set_deadline_misses(loop.deadline_misses);
      out->set_healthy(loop.healthy);
      healthy = healthy && loop.healthy;
    }
    resp->set_healthy(healthy);
    const auto mapping = deps_.mapping->Get();
    resp->mutable_pose()->set_x_m(mapping->pose.x);
    resp->mutable_pose()->set_y_m(mapping->pose.y);
    resp->mutable_pose()->set_theta_rad(mapping->pose.theta);
    resp->set_mapping_mode(mapping->localizing                       ? v1::MAPPING_MODE_LOCALIZING
                           : deps_.mapping->map_builder() != nullptr ? v1::MAPPING_MODE_MAPPING
                                                                     : v1::MAPPING_MODE_ODOMETRY);
    resp->set_localized(mapping->localized);
    resp->set_localization_score(mapping->localization_score);
    auto active = deps_.store->ActiveMap();
    if (!active.ok()) return ToGrpc(active.status());
    resp->set_active_map(active->name);
    return grpc::Status::OK;
  });
}

namespace {

// Fills a room from the map products (graph rooms and extra rooms) and its
// label.
void FillRoom(uint64_t room_id, const std::string& label, const MapProducts& products,
              navgraph::RoomId robot_room, v1::Room* out) {
  out->set_room_id(room_id);
  out->set_label(label);
  const navgraph::RoomId id(static_cast<int32_t>(room_id));
  const bool known = room_id <= INT32_MAX && products.HasRoom(id);
  out->set_mapped(known);
  if (!known) return;
  const navgraph::Room* room = products.rooms.FindRoom(id);
  out->set_nodes(room != nullptr ? static_cast<uint32_t>(room->nodes.size()) : 0u);
  const double cell_m2 = products.areas.resolution_m * products.areas.resolution_m;
  out->set_area_m2(static_cast<double>(products.areas.AreaCells(id)) * cell_m2);
  for (const navgraph::RoomPolygon& poly : products.areas.polygons) {
    if (poly.room != id) continue;
    for (const Eigen::Vector2d& v : poly.vertices_m) {
      v1::Point2D* p = out->add_polygon();
      p->set_x_m(v.x());
      p->set_y_m(v.y());
    }
    break;  // the first (largest) outline
  }
  out->set_robot_inside(robot_room.valid() && robot_room == id);
}

// The room the robot is in now, as the products segment the map.
navgraph::RoomId RobotRoom(const MapProducts& products, const MappingSnapshot& mapping) {
  return products.RoomOf(mapping.current_node, mapping.current_room, mapping.pose.x,
                         mapping.pose.y);
}

std::string LabelOf(const std::vector<store::RoomLabel>& labels, uint64_t room_id) {
  for (const auto& l : labels) {
    if (l.room_id == room_id) return l.label;
  }
  return "";
}

}  // namespace

grpc::Status SeekmapApi::ListRooms(const v1::ListRoomsRequest&,
                                   v1::ListRoomsResponse* resp) noexcept {
  return Guard("ListRooms", [&] {
    auto active = deps_.store->ListActiveRoomLabels();
    if (!active.ok()) return ToGrpc(active.status());
    resp->set_map(active->first.name);
    const auto products = deps_.mapping->Products();
    const navgraph::RoomId robot_room = RobotRoom(*products, *deps_.mapping->Get());
    std::vector<uint64_t> ids;
    for (navgraph::RoomId r : products->RoomIds()) ids.push_back(static_cast<uint64_t>(r.value));
    // Labelled rooms the current segmentation does not have are listed too
    // (mapped = false), so that no label is silently lost.
    for (const auto& l : active->second) ids.push_back(l.room_id);
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    for (uint64_t id : ids) {
      FillRoom(id, LabelOf(active->second, id), *products, robot_room, resp->add_rooms());
    }
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::LabelRoom(const v1::LabelRoomRequest& req, v1::Room* resp) noexcept {
  return Guard("LabelRoom", [&] {
    uint64_t room_id = req.room_id();
    const auto products = deps_.mapping->Products();
    const navgraph::RoomId robot_room = RobotRoom(*products, *deps_.mapping->Get());
    if (req.current_room()) {
      if (room_id != 0) {
        return InvalidArgument("room_id: must be 0 (unset) when current_room is true");
      }
      if (!robot_room.valid()) {
        return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                            "current_room: the robot is in no known room yet");
      }
      room_id = static_cast<uint64_t>(robot_room.value);
    }
    if (room_id == 0) {
      return InvalidArgument("room_id: must be set (non-zero), or current_room true");
    }
    auto name = NormalizeLabel("name", req.name());
    if (!name.ok()) return ToGrpc(name.status());
    auto active = deps_.store->ListActiveRoomLabels();
    if (!active.ok()) return ToGrpc(active.status());
    const bool labelled =
        std::any_of(active->second.begin(), active->second.end(),
                    [&](const store::RoomLabel& l) { return l.room_id == room_id; });
    if (!MayLabel(*products, room_id, labelled)) {
      return grpc::Status(grpc::StatusCode::NOT_FOUND,
                          absl::StrCat("room_id: no room ", room_id, " in the active map"));
    }
    auto stored = deps_.store->SetActiveRoomLabel(room_id, *name);
    if (!stored.ok()) return ToGrpc(stored.status());
    FillRoom(room_id, *name, *products, robot_room, resp);
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::ClearLabel(const v1::ClearLabelRequest& req, v1::Room* resp) noexcept {
  return Guard("ClearLabel", [&] {
    if (req.room_id() == 0) return InvalidArgument("room_id: must be set (non-zero)");
    auto cleared = deps_.store->ClearActiveRoomLabel(req.room_id());
    if (!cleared.ok()) return ToGrpc(cleared.status());
    const auto products = deps_.mapping->Products();
    FillRoom(req.room_id(), "", *products, RobotRoom(*products, *deps_.mapping->Get()), resp);
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::GetNavGraph(const v1::GetNavGraphRequest&, v1::NavGraph* resp) noexcept {
  return Guard("GetNavGraph", [&] {
    auto active = deps_.store->ActiveMap();
    if (!active.ok()) return ToGrpc(active.status());
    resp->set_map(active->name);
    const auto products = deps_.mapping->Products();
    for (const navgraph::Node& n : products->graph.nodes()) {
      v1::NavNode* out = resp->add_nodes();
      out->set_node_id(static_cast<uint64_t>(n.id.value));
      out->mutable_pose()->set_x_m(n.x_m);
      out->mutable_pose()->set_y_m(n.y_m);
      out->mutable_pose()->set_theta_rad(n.theta_rad);
      const navgraph::RoomId room = products->rooms.RoomOfNode(n.id);
      out->set_room_id(room.valid() ? static_cast<uint64_t>(room.value) : 0);
      out->set_door(n.IsDoor());
      if (n.IsDoor()) out->set_door_width_m(n.door.width_m());
      if (n.kind == navgraph::NodeKind::kPlace) {
        v1::Place* place = resp->add_places();
        place->set_name(n.name);
        *place->mutable_pose() = out->pose();
        place->set_node_id(out->node_id());
        place->set_room_id(out->room_id());
      }
    }
    for (const navgraph::Edge& e : products->graph.edges()) {
      v1::NavEdge* out = resp->add_edges();
      out->set_from_node_id(static_cast<uint64_t>(e.a.value));
      out->set_to_node_id(static_cast<uint64_t>(e.b.value));
      out->set_traversals(static_cast<uint32_t>(e.traversals));
    }
    resp->set_dropped_doors(static_cast<uint32_t>(products->dropped_doors));
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::RoomAt(const v1::RoomAtRequest& req, v1::Room* resp) noexcept {
  return Guard("RoomAt", [&] {
    if (!std::isfinite(req.x_m()) || !std::isfinite(req.y_m())) {
      return InvalidArgument("x_m, y_m: must be finite numbers");
    }
    const auto products = deps_.mapping->Products();
    const navgraph::RoomId room = products->areas.RoomAt(req.x_m(), req.y_m());
    if (!room.valid() || room.value == 0) {
      return grpc::Status(grpc::StatusCode::NOT_FOUND,
                          absl::StrCat("no room at (", req.x_m(), ", ", req.y_m(), ")"));
    }
    auto active = deps_.store->ListActiveRoomLabels();
    if (!active.ok()) return ToGrpc(active.status());
    const uint64_t id = static_cast<uint64_t>(room.value);
    FillRoom(id, LabelOf(active->second, id), *products,
             RobotRoom(*products, *deps_.mapping->Get()), resp);
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::AddPlace(const v1::AddPlaceRequest& req, v1::Place* resp) noexcept {
  return Guard("AddPlace", [&]() -> grpc::Status {
    auto name = NormalizeLabel("name", req.name());
    if (!name.ok()) return ToGrpc(name.status());
    std::optional<Rigid2> pose;
    if (req.has_pose()) {
      const auto& p = req.pose();
      if (!std::isfinite(p.x_m()) || !std::isfinite(p.y_m()) || !std::isfinite(p.theta_rad())) {
        return InvalidArgument("pose: must be finite numbers");
      }
      pose = Rigid2{p.x_m(), p.y_m(), p.theta_rad()};
    }
    auto added = deps_.mapping->commands().Post<v1::Place>(
        [name = *name, pose](MappingState& s) -> absl::StatusOr<v1::Place> {
          const Rigid2 at = pose.value_or(Rigid2{s.pose.x, s.pose.y, s.pose.theta});
          const navgraph::NodeId node = s.nav->AddPlace(name, at);
          v1::Place place;
          place.set_name(name);
          place.mutable_pose()->set_x_m(at.x);
          place.mutable_pose()->set_y_m(at.y);
          place.mutable_pose()->set_theta_rad(at.theta);
          place.set_node_id(static_cast<uint64_t>(node.value));
          const navgraph::RoomId room = s.nav->rooms().RoomOfNode(node);
          place.set_room_id(room.valid() ? static_cast<uint64_t>(room.value) : 0);
          return place;
        });
    auto got = AwaitCommand(added, deps_.command_timeout, "mapping");
    if (!got.ok()) return ToGrpc(got.status());
    *resp = *std::move(got);
    // The room as the products segment the map (the place's node is newer
    // than them, or moved: by its point and the mapping thread's room).
    const navgraph::RoomId graph_room =
        resp->room_id() != 0 ? navgraph::RoomId(static_cast<int32_t>(resp->room_id()))
                             : navgraph::RoomId();
    const navgraph::RoomId room = deps_.mapping->Products()->RoomOf(
        navgraph::NodeId(), graph_room, resp->pose().x_m(), resp->pose().y_m());
    resp->set_room_id(room.valid() ? static_cast<uint64_t>(room.value) : 0);
    return grpc::Status::OK;
  });
}

namespace {

// map_server colours of one occupancy cell (percent, -1 unknown).
uint8_t MapServerGrey(int8_t v) {
  if (v == mapping::OccupancyGrid::kUnknown) return 205;
  if (v > 65) return 0;
  if (v < 20) return 254;
  return 205;
}

}  // namespace

grpc::Status SeekmapApi::GetMap(const v1::GetMapRequest& req, v1::GetMapResponse* resp) noexcept {
  return Guard("GetMap", [&]() -> grpc::Status {
    if (!v1::MapImageFormat_IsValid(req.format())) {
      return InvalidArgument(absl::StrCat("format: unknown value ", req.format()));
    }
    const auto products = deps_.mapping->Products();
    const mapping::OccupancyGrid& grid = products->grid;
    if (grid.width == 0 || grid.height == 0) {
      return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                          "no map yet (no laser scans integrated, or SLAM is disabled)");
    }
    const v1::MapImageFormat format = req.format() == v1::MAP_IMAGE_FORMAT_PGM
                                          ? v1::MAP_IMAGE_FORMAT_PGM
                                          : v1::MAP_IMAGE_FORMAT_PNG;
    if (format == v1::MAP_IMAGE_FORMAT_PGM) {
      resp->set_image(mapping::EncodeMapServer(grid, "map.pgm").pgm);
    } else {
      cv::Mat image(grid.height, grid.width, CV_8UC1);
      for (int j = 0; j < grid.height; ++j) {
        uint8_t* row = image.ptr<uint8_t>(grid.height - 1 - j);
        for (int i = 0; i < grid.width; ++i) row[i] = MapServerGrey(grid.at(i, j));
      }
      std::vector<uint8_t> png;
      cv::imencode(".png", image, png);
      resp->set_image(std::string(png.begin(), png.end()));
    }
    resp->set_format(format);
    resp->set_width(static_cast<uint32_t>(grid.width));
    resp->set_height(static_cast<uint32_t>(grid.height));
    resp->set_resolution_m(grid.resolution_m);
    resp->mutable_origin()->set_x_m(grid.origin.x());
    resp->mutable_origin()->set_y_m(grid.origin.y());
    resp->set_laser_scans(products->laser_scans);
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::ExportMap(const v1::ExportMapRequest& req,
                                   v1::ExportMapResponse* resp) noexcept {
  return Guard("ExportMap", [&]() -> grpc::Status {
    std::string name = req.name();
    if (name.empty()) {
      auto active = deps_.store->ActiveMap();
      if (!active.ok()) return ToGrpc(active.status());
      name = active->name;
    }
    if (absl::Status valid = ValidateMapName("name", name); !valid.ok()) return ToGrpc(valid);
    const auto products = deps_.mapping->Products();
    if (products->grid.width == 0 || products->grid.height == 0) {
      return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                          "no map yet (no laser scans integrated, or SLAM is disabled)");
    }
    const mapping::MapServerFiles files =
        mapping::EncodeMapServer(products->grid, absl::StrCat(name, ".pgm"));
    resp->set_yaml_file_name(absl::StrCat(name, ".yaml"));
    resp->set_yaml(files.yaml);
    resp->set_pgm_file_name(absl::StrCat(name, ".pgm"));
    resp->set_pgm(files.pgm);
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::TeachObject(const v1::TeachObjectRequest& req,
                                     v1::TeachObjectResponse* resp) noexcept {
  return Guard("TeachObject", [&]() -> grpc::Status {
    auto name = NormalizeLabel("name", req.name());
    if (!name.ok()) return ToGrpc(name.status());
    auto taught = daemon::TeachObject(*name, req.object_image(), req.background_image(),
                                      req.mask_png(), req.dry_run(), deps_.objects);
    if (!taught.ok()) return ToGrpc(taught.status());
    const vision::TeachingResult& seg = taught->segmentation;
    resp->set_threshold(static_cast<uint32_t>(std::max(seg.threshold, 0)));
    resp->set_mask_pixels(static_cast<uint64_t>(seg.mask_pixels));
    resp->set_bbox_x(static_cast<uint32_t>(seg.bounding_box.x));
    resp->set_bbox_y(static_cast<uint32_t>(seg.bounding_box.y));
    resp->set_bbox_width(static_cast<uint32_t>(seg.bounding_box.width));
    resp->set_bbox_height(static_cast<uint32_t>(seg.bounding_box.height));
    resp->set_clusters(static_cast<uint32_t>(taught->clusters));
    resp->set_sift_keypoints(static_cast<uint32_t>(taught->sift_keypoints));
    v1::Object* object = resp->mutable_object();
    if (req.dry_run()) {
      object->set_name(*name);
      object->set_thumbnail_png(taught->thumbnail_png);
      object->set_mask_png(taught->mask_png);
      return grpc::Status::OK;
    }
    store::NewObject row;
    row.name = *name;
    row.model_version = kObjectModelFormatVersion;
    row.model = std::move(taught->model);
    row.thumbnail_png = taught->thumbnail_png;
    row.mask_png = taught->mask_png;
    auto stored = deps_.store->InsertObject(row);
    if (!stored.ok()) return ToGrpc(stored.status());
    ToProto(*stored, object);
    object->set_thumbnail_png(taught->thumbnail_png);
    object->set_mask_png(taught->mask_png);
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::DetectObjects(const v1::DetectObjectsRequest& req,
                                       v1::DetectObjectsResponse* resp) noexcept {
  return Guard("DetectObjects", [&]() -> grpc::Status {
    const auto start = std::chrono::steady_clock::now();
    if (req.max_hypotheses() > 1000) {
      return InvalidArgument(
          absl::StrCat("max_hypotheses: must be in 0..1000, got ", req.max_hypotheses()));
    }
    auto image = DecodeImage(req.image(), "image");
    if (!image.ok()) return ToGrpc(image.status());
    auto rows = deps_.store->ListObjectModels();
    if (!rows.ok()) return ToGrpc(rows.status());
    if (rows->empty()) {
      return grpc::Status(grpc::StatusCode::NOT_FOUND, "no objects taught yet (TeachObject)");
    }
    std::vector<LoadedObject> objects;
    for (const std::string& wanted : req.names()) {
      const std::string key = FoldCase(wanted);
      const bool known = std::any_of(rows->begin(), rows->end(),
                                     [&](const auto& r) { return FoldCase(r.name) == key; });
      if (!known) return InvalidArgument(absl::StrCat("names: no object named '", wanted, "'"));
    }
    for (const auto& row : *rows) {
      if (!req.names().empty() &&
          std::none_of(req.names().begin(), req.names().end(),
                       [&](const std::string& n) { return FoldCase(n) == FoldCase(row.name); })) {
        continue;
      }
      auto loaded = ParseObjectModel(row.object_id, row.name, row.model_version, row.model);
      if (!loaded.ok()) return ToGrpc(loaded.status());
      objects.push_back(*std::move(loaded));
    }
    const size_t max_h = req.max_hypotheses() == 0 ? 10 : req.max_hypotheses();
    auto found = daemon::DetectObjects(*image, objects, req.verify(), max_h, req.vote_matrix(),
                                       deps_.objects);
    if (!found.ok()) return ToGrpc(found.status());
    const auto set = [](const vision::Hypothesis& h, v1::Hypothesis* out) {
      out->set_x(h.x);
      out->set_y(h.y);
      out->set_score(h.score);
    };
    for (const auto& r : *found) {
      v1::ObjectDetection* d = resp->add_detections();
      d->set_object_id(r.object_id);
      d->set_name(r.name);
      for (const auto& h : r.hypotheses) set(h, d->add_hypotheses());
      set(r.strongest, d->mutable_strongest());
      d->set_threshold(r.threshold);
      d->set_verified(r.verified);
      d->set_sift_matches(static_cast<uint32_t>(r.sift_matches));
      d->set_verified_x(r.verified_x);
      d->set_verified_y(r.verified_y);
      d->set_vote_matrix_png(r.vote_matrix_png);
    }
    resp->set_elapsed_ms(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::ListObjects(const v1::ListObjectsRequest&,
                                     v1::ListObjectsResponse* resp) noexcept {
  return Guard("ListObjects", [&] {
    auto objects = deps_.store->ListObjects();
    if (!objects.ok()) return ToGrpc(objects.status());
    for (const auto& o : *objects) ToProto(o, resp->add_objects());
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::GetObject(const v1::GetObjectRequest& req, v1::Object* resp) noexcept {
  return Guard("GetObject", [&] {
    const bool by_id = req.object_id() != 0;
    const bool by_name = !req.name().empty();
    if (by_id == by_name) {
      return InvalidArgument("object_id, name: set exactly one of them");
    }
    auto object = by_id ? deps_.store->GetObject(req.object_id(), true)
                        : deps_.store->GetObjectByName(req.name(), true);
    if (!object.ok()) return ToGrpc(object.status());
    ToProto(*object, resp);
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::RenameObject(const v1::RenameObjectRequest& req,
                                      v1::Object* resp) noexcept {
  return Guard("RenameObject", [&] {
    if (req.object_id() == 0) return InvalidArgument("object_id: must be set (non-zero)");
    auto name = NormalizeLabel("new_name", req.new_name());
    if (!name.ok()) return ToGrpc(name.status());
    auto object = deps_.store->RenameObject(req.object_id(), *name);
    if (!object.ok()) return ToGrpc(object.status());
    ToProto(*object, resp);
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::DeleteObject(const v1::DeleteObjectRequest& req,
                                      v1::DeleteObjectResponse*) noexcept {
  return Guard("DeleteObject", [&] {
    if (req.object_id() == 0) return InvalidArgument("object_id: must be set (non-zero)");
    return ToGrpc(deps_.store->DeleteObject(req.object_id()));
  });
}

grpc::Status SeekmapApi::ListMaps(const v1::ListMapsRequest&, v1::ListMapsResponse* resp) noexcept {
  return Guard("ListMaps", [&] {
    auto maps = deps_.store->ListMaps();
    if (!maps.ok()) return ToGrpc(maps.status());
    for (const auto& m : *maps) ToProto(m, resp->add_maps());
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::SaveMap(const v1::SaveMapRequest& req, v1::MapInfo* resp) noexcept {
  return Guard("SaveMap", [&] {
    if (!req.name().empty()) {
      absl::Status valid = ValidateMapName("name", req.name());
      if (!valid.ok()) return ToGrpc(valid);
    }
    absl::MutexLock lock(&maps_mu_);
    // Copy the state on the mapping thread (cheap); serialise here.
    Mapping* mapping = deps_.mapping;
    auto future = mapping->commands().Post<std::pair<MappingState, mapping::MapBuilderView>>(
        [mapping](
            MappingState& s) -> absl::StatusOr<std::pair<MappingState, mapping::MapBuilderView>> {
          const auto builder = mapping->map_builder();
          return std::pair{s, builder ? builder->View() : mapping::MapBuilderView()};
        });
    auto taken = AwaitCommand(future, deps_.command_timeout, "mapping");
    if (!taken.ok()) return ToGrpc(taken.status());
    MappingState* state = &taken->first;
    {
      // Extra-room ids the latest products gave out (a label may already
      // name one) are never given again after a restart.
      const auto products = deps_.mapping->Products();
      if (products->generation == state->generation) {
        state->next_extra_room_id =
            std::max(state->next_extra_room_id, products->areas.next_extra_room_id);
        // Their cells too: a restore gives the same rooms the same ids.
        if (products->areas.width > 0) {
          state->extra_room_areas = std::make_shared<const navgraph::RoomAreas>(
              navgraph::ExtraRoomsOnly(products->areas));
        }
      }
    }
    if (!state->slam_map && !state->localizer) {
      // Mapping: the SLAM map as it stands (the view shares the builder's
      // nodes; copied here, off the loop).
      auto frozen = std::make_shared<mapping::FrozenMap>(taken->second.Freeze());
      if (!frozen->nodes.empty()) state->slam_map = std::move(frozen);
    }
    const std::string blob = SerializeMappingState(*state);
    if (deps_.max_map_bytes > 0 && blob.size() > deps_.max_map_bytes) {
      return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                          absl::StrCat("mapping state is ", blob.size(),
                                       " bytes, more than the limit of ", deps_.max_map_bytes));
    }
    auto saved = deps_.store->SaveMap(req.name(), req.overwrite(), kMappingFormatVersion, blob,
                                      state->laser_scans);
    if (!saved.ok()) return ToGrpc(saved.status());
    ToProto(*saved, resp);
    return grpc::Status::OK;
  });
}

// GCC 12 reports -Wmaybe-uninitialized inside absl's raw_hash_set (the
// navgraph's hash maps) when a MappingState is moved out of the loop's
// state below: a false positive (as in mapping.cc).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
grpc::Status SeekmapApi::LoadMap(const v1::LoadMapRequest& req, v1::MapInfo* resp) noexcept {
  return Guard("LoadMap", [&] {
    absl::Status valid = ValidateMapName("name", req.name());
    if (!valid.ok()) return ToGrpc(valid);
    absl::MutexLock lock(&maps_mu_);
    auto stored = deps_.store->ReadMap(req.name());
    if (!stored.ok()) return ToGrpc(stored.status());
    auto state = ParseMappingState(stored->first.format_version, stored->second);
    if (!state.ok()) {
      return ToGrpc(absl::FailedPreconditionError(
          absl::StrCat("name: map '", req.name(), "': ", std::string(state.status().message()))));
    }
    if (auto labels = deps_.store->ListRoomLabels(stored->first.id); labels.ok()) {
      std::vector<uint64_t> ids;
      for (const store::RoomLabel& l : *labels) ids.push_back(l.room_id);
      RaiseRoomIdsAboveLabels(ids, &*state);
    }
    if (state->slam_map) {
      // Localisation in the loaded map; built here, off the mapping loop
      // (rendering the map takes about a second for a building).
      auto localizer = deps_.mapping->CreateLocalizer(state->slam_map);
      if (!localizer.ok()) {
        return ToGrpc(absl::FailedPreconditionError(absl::StrCat(
            "name: map '", req.name(), "': ", std::string(localizer.status().message()))));
      }
      state->localizer = *std::move(localizer);
      if (req.has_initial_pose()) {
        const v1::Pose2D& p = req.initial_pose();
        if (!std::isfinite(p.x_m()) || !std::isfinite(p.y_m()) || !std::isfinite(p.theta_rad())) {
          return InvalidArgument("initial_pose: must be finite");
        }
        state->localizer->SetPose({p.x_m(), p.y_m(), p.theta_rad()});
      }
    } else if (req.has_initial_pose()) {
      return ToGrpc(absl::FailedPreconditionError(
          absl::StrCat("initial_pose: map '", req.name(),
                       "' has no SLAM map to localise in (saved by an older version)")));
    }
    // Swap the state in on the mapping thread, keeping the old one so the
    // swap can be undone if the store cannot record the new active map.
    auto incoming = std::make_shared<MappingState>(std::move(*state));
    auto swap_in = deps_.mapping->commands().Post<MappingState>(
        [incoming](MappingState& s) -> absl::StatusOr<MappingState> {
          MappingState old = std::move(s);
          s = std::move(*incoming);
          return old;
        });
    auto previous = AwaitCommand(swap_in, deps_.command_timeout, "mapping");
    if (!previous.ok()) return ToGrpc(previous.status());
    auto activated = deps_.store->ActivateMap(req.name());
    if (!activated.ok()) {
      auto old = std::make_shared<MappingState>(std::move(*previous));
      auto undo =
          deps_.mapping->commands().Post<bool>([old](MappingState& s) -> absl::StatusOr<bool> {
            s = std::move(*old);
            return true;
          });
      (void)AwaitCommand(undo, deps_.command_timeout, "mapping");
      return ToGrpc(activated.status());
    }
    ToProto(*activated, resp);
    return grpc::Status::OK;
  });
}
#pragma GCC diagnostic pop

grpc::Status SeekmapApi::NewMap(const v1::NewMapRequest& req, v1::MapInfo* resp) noexcept {
  return Guard("NewMap", [&] {
    absl::Status valid = ValidateMapName("name", req.name());
    if (!valid.ok()) return ToGrpc(valid);
    absl::MutexLock lock(&maps_mu_);
    auto created = deps_.store->CreateMap(req.name());
    if (!created.ok()) return ToGrpc(created.status());
    Mapping* mapping = deps_.mapping;
    auto reset = mapping->commands().Post<bool>([mapping](MappingState&) -> absl::StatusOr<bool> {
      absl::Status started = mapping->StartNewMap();
      if (!started.ok()) return started;
      return true;
    });
    auto done = AwaitCommand(reset, deps_.command_timeout, "mapping");
    if (!done.ok()) return ToGrpc(done.status());
    ToProto(*created, resp);
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::DeleteMap(const v1::DeleteMapRequest& req,
                                   v1::DeleteMapResponse*) noexcept {
  return Guard("DeleteMap", [&] {
    absl::Status valid = ValidateMapName("name", req.name());
    if (!valid.ok()) return ToGrpc(valid);
    absl::MutexLock lock(&maps_mu_);
    return ToGrpc(deps_.store->DeleteMap(req.name()));
  });
}

grpc::Status SeekmapApi::GetTrajectory(const v1::GetTrajectoryRequest& req,
                                       v1::GetTrajectoryResponse* resp) noexcept {
  return Guard("GetTrajectory", [&]() -> grpc::Status {
    if (req.stride() > 10000) {
      return InvalidArgument(absl::StrCat("stride: must be in 0..10000, got ", req.stride()));
    }
    if (req.max_poses() > 1000000) {
      return InvalidArgument(
          absl::StrCat("max_poses: must be in 0..1000000, got ", req.max_poses()));
    }
    const size_t stride = std::max<uint32_t>(req.stride(), 1);
    const size_t max_poses = req.max_poses() == 0 ? 100000 : req.max_poses();
    std::vector<std::pair<double, sensors::Pose2>> poses;
    const auto builder = deps_.mapping->map_builder();
    if (builder != nullptr && !deps_.mapping->Get()->localizing) {
      Mapping* mapping = deps_.mapping;
      auto viewed = mapping->commands().Post<mapping::MapBuilderView>(
          [mapping](MappingState&) -> absl::StatusOr<mapping::MapBuilderView> {
            const auto b = mapping->map_builder();
            return b ? b->View() : mapping::MapBuilderView();
          });
      auto view = AwaitCommand(viewed, deps_.command_timeout, "mapping");
      if (!view.ok()) return ToGrpc(view.status());
      for (const auto& p : view->Trajectory()) {
        poses.push_back({p.timestamp_s, {p.pose.x, p.pose.y, p.pose.theta}});
      }
      resp->set_optimised(true);
    } else {
      auto copied = deps_.mapping->commands().Post<std::vector<sensors::Pose2>>(
          [](MappingState& s) -> absl::StatusOr<std::vector<sensors::Pose2>> {
            return s.trajectory;
          });
      auto got = AwaitCommand(copied, deps_.command_timeout, "mapping");
      if (!got.ok()) return ToGrpc(got.status());
      for (const auto& p : *got) poses.push_back({0.0, p});
    }
    resp->set_total_poses(poses.size());
    std::vector<size_t> picked;
    for (size_t i = 0; i < poses.size(); i += stride) picked.push_back(i);
    if (!poses.empty() && picked.back() != poses.size() - 1) picked.push_back(poses.size() - 1);
    const size_t first = picked.size() > max_poses ? picked.size() - max_poses : 0;
    resp->mutable_poses()->Reserve(static_cast<int>(picked.size() - first));
    for (size_t k = first; k < picked.size(); ++k) {
      const auto& [t, pose] = poses[picked[k]];
      v1::TimedPose* out = resp->add_poses();
      out->set_timestamp_s(t);
      out->mutable_pose()->set_x_m(pose.x);
      out->mutable_pose()->set_y_m(pose.y);
      out->mutable_pose()->set_theta_rad(pose.theta);
    }
    return grpc::Status::OK;
  });
}

grpc::Status SeekmapApi::StreamPose(const v1::StreamPoseRequest& req,
                                    const std::function<bool(const v1::PoseUpdate&)>& write,
                                    const std::function<bool()>& cancelled) noexcept {
  return Guard("StreamPose", [&]() -> grpc::Status {
    if (!std::isfinite(req.rate_hz()) || req.rate_hz() < 0.0 || req.rate_hz() > 50.0) {
      return InvalidArgument(absl::StrCat("rate_hz: must be in 0..50, got ", req.rate_hz()));
    }
    const double rate = req.rate_hz() == 0.0 ? 10.0 : req.rate_hz();
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / rate));
    constexpr auto kHeartbeat = std::chrono::seconds(1);
    std::shared_ptr<const MappingSnapshot> last;
    auto last_sent = std::chrono::steady_clock::time_point{};
    while (!shutting_down_.load() && !cancelled()) {
      const auto now = std::chrono::steady_clock::now();
      auto snap = deps_.mapping->Get();
      const bool changed = !last || snap->laser_scans != last->laser_scans ||
                           snap->odometry_readings != last->odometry_readings;
      if (changed || now - last_sent >= kHeartbeat) {
        v1::PoseUpdate update;
        update.set_timestamp_s(snap->last_scan_time_s);
        update.mutable_pose()->set_x_m(snap->pose.x);
        update.mutable_pose()->set_y_m(snap->pose.y);
        update.mutable_pose()->set_theta_rad(snap->pose.theta);
        update.set_laser_scans(snap->laser_scans);
        update.set_localized(!snap->localizing || snap->localized);
        if (!write(update)) break;
        last = std::move(snap);
        last_sent = now;
      }
      // Short sleeps so that a shutdown or a cancel ends the stream quickly.
      const auto wake = now + period;
      while (std::chrono::steady_clock::now() < wake && !shutting_down_.load()) {
        std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
            wake - std::chrono::steady_clock::now(), std::chrono::milliseconds(50)));
      }
    }
    return grpc::Status::OK;
  });
}

}  // namespace seekmap::daemon
