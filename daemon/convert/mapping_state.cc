#include "daemon/convert/mapping_state.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "seekmap/v1/mapping_state.pb.h"

namespace seekmap::convert {

using runtime::MappingState;

namespace {

int32_t ToMm(double metres) { return static_cast<int32_t>(std::lround(metres * 1000.0)); }

void PutCloud(const slam::PointCloud& cloud, google::protobuf::RepeatedField<int32_t>* out) {
  out->Reserve(2 * static_cast<int>(cloud.size()));
  for (const Eigen::Vector2f& p : cloud) {
    out->Add(ToMm(p.x()));
    out->Add(ToMm(p.y()));
  }
}

absl::Status GetCloud(const google::protobuf::RepeatedField<int32_t>& in, slam::PointCloud* out) {
  if (in.size() % 2 != 0) return absl::FailedPreconditionError("odd number of coordinates");
  out->reserve(static_cast<size_t>(in.size() / 2));
  for (int i = 0; i < in.size(); i += 2) out->emplace_back(in[i] * 1e-3f, in[i + 1] * 1e-3f);
  return absl::OkStatus();
}

void PutSlamMap(const mapping::FrozenMap& map, v1::StoredSlamMap* out) {
  out->mutable_nodes()->Reserve(static_cast<int>(map.nodes.size()));
  for (const mapping::FrozenMapNode& node : map.nodes) {
    v1::StoredSlamNode* n = out->add_nodes();
    n->set_timestamp_s(node.timestamp_s);
    n->mutable_pose()->set_x_m(node.pose.x);
    n->mutable_pose()->set_y_m(node.pose.y);
    n->mutable_pose()->set_theta_rad(node.pose.theta);
    n->set_origin_x_mm(ToMm(node.range_data.origin.x()));
    n->set_origin_y_mm(ToMm(node.range_data.origin.y()));
    PutCloud(node.range_data.returns, n->mutable_returns_mm());
    PutCloud(node.range_data.misses, n->mutable_misses_mm());
  }
  for (const slam::LineSegment& line : map.lines) {
    for (const double v : {line.start.x(), line.start.y(), line.end.x(), line.end.y()}) {
      out->add_lines_mm(ToMm(v));
    }
  }
}

absl::StatusOr<std::shared_ptr<const mapping::FrozenMap>> GetSlamMap(const v1::StoredSlamMap& in) {
  auto map = std::make_shared<mapping::FrozenMap>();
  map->nodes.reserve(static_cast<size_t>(in.nodes_size()));
  for (int i = 0; i < in.nodes_size(); ++i) {
    const v1::StoredSlamNode& n = in.nodes(i);
    mapping::FrozenMapNode& node = map->nodes.emplace_back();
    node.timestamp_s = n.timestamp_s();
    node.pose = {n.pose().x_m(), n.pose().y_m(), n.pose().theta_rad()};
    if (!std::isfinite(node.pose.x) || !std::isfinite(node.pose.y) ||
        !std::isfinite(node.pose.theta)) {
      return absl::FailedPreconditionError(absl::StrCat("SLAM map node ", i, ": non-finite pose"));
    }
    node.range_data.origin = Eigen::Vector2f(n.origin_x_mm() * 1e-3f, n.origin_y_mm() * 1e-3f);
    for (auto [field, cloud] : {std::pair{&n.returns_mm(), &node.range_data.returns},
                                std::pair{&n.misses_mm(), &node.range_data.misses}}) {
      if (absl::Status s = GetCloud(*field, cloud); !s.ok()) {
        return absl::FailedPreconditionError(
            absl::StrCat("SLAM map node ", i, ": ", std::string(s.message())));
      }
    }
  }
  if (in.lines_mm_size() % 4 != 0) {
    return absl::FailedPreconditionError("SLAM map lines: not 4 coordinates per line");
  }
  for (int i = 0; i < in.lines_mm_size(); i += 4) {
    slam::LineSegment& line = map->lines.emplace_back();
    line.start = Eigen::Vector2d(in.lines_mm(i), in.lines_mm(i + 1)) * 1e-3;
    line.end = Eigen::Vector2d(in.lines_mm(i + 2), in.lines_mm(i + 3)) * 1e-3;
  }
  return std::shared_ptr<const mapping::FrozenMap>(std::move(map));
}

void PutRoomAreas(const navgraph::RoomAreas& areas, v1::StoredRoomAreas* out) {
  out->set_width(areas.width);
  out->set_height(areas.height);
  out->set_resolution_m(areas.resolution_m);
  out->set_origin_x_m(areas.origin_x_m);
  out->set_origin_y_m(areas.origin_y_m);
  for (navgraph::RoomId r : areas.extra_rooms) out->add_room_ids(r.value);
  for (size_t i = 0; i < areas.labels.size();) {
    size_t j = i + 1;
    while (j < areas.labels.size() && areas.labels[j] == areas.labels[i]) ++j;
    out->add_label_runs(areas.labels[i]);
    out->add_label_runs(static_cast<int32_t>(j - i));
    i = j;
  }
  int32_t begin = 0;
  for (const navgraph::RoomPolygon& polygon : areas.polygons) {
    out->add_polygon_rooms(polygon.room.value);
    out->add_polygon_begin(begin);
    for (const Eigen::Vector2d& v : polygon.vertices_m) {
      out->add_polygon_mm(ToMm(v.x()));
      out->add_polygon_mm(ToMm(v.y()));
    }
    begin += static_cast<int32_t>(polygon.vertices_m.size());
  }
  out->add_polygon_begin(begin);
}

// Grids of more cells are refused as corrupt (a 2 km square at 5 cm).
constexpr int64_t kMaxStoredAreaCells = int64_t{1} << 31;

absl::StatusOr<std::shared_ptr<const navgraph::RoomAreas>> GetRoomAreas(
    const v1::StoredRoomAreas& in, int32_t next_extra_room_id) {
  auto corrupt = [](const std::string& what) {
    return absl::FailedPreconditionError(
        absl::StrCat("stored map's room areas are corrupt: ", what));
  };
  const int64_t cells = static_cast<int64_t>(in.width()) * in.height();
  if (in.width() <= 0 || in.height() <= 0 || cells > kMaxStoredAreaCells) {
    return corrupt(absl::StrCat("grid of ", in.width(), " x ", in.height(), " cells"));
  }
  if (!(in.resolution_m() > 0) || !std::isfinite(in.resolution_m()) ||
      !std::isfinite(in.origin_x_m()) || !std::isfinite(in.origin_y_m())) {
    return corrupt("resolution or origin not finite and positive");
  }
  auto areas = std::make_shared<navgraph::RoomAreas>();
  areas->width = in.width();
  areas->height = in.height();
  areas->resolution_m = in.resolution_m();
  areas->origin_x_m = in.origin_x_m();
  areas->origin_y_m = in.origin_y_m();
  areas->next_extra_room_id = next_extra_room_id;
  absl::flat_hash_set<int32_t> ids;
  for (int32_t id : in.room_ids()) {
    if (id < navgraph::kFirstExtraRoomId || id >= next_extra_room_id || !ids.insert(id).second) {
      return corrupt(absl::StrCat("room id ", id, " out of range or repeated"));
    }
    areas->extra_rooms.push_back(navgraph::RoomId(id));
  }
  if (in.label_runs_size() % 2 != 0) return corrupt("odd number of label run entries");
  // The runs must cover the grid before any memory is taken for it (a
  // corrupt size must not cost gigabytes).
  int64_t covered = 0;
  for (int i = 1; i < in.label_runs_size(); i += 2) covered += std::max(in.label_runs(i), 0);
  if (covered != cells) return corrupt("label runs do not cover the grid");
  areas->labels.reserve(static_cast<size_t>(cells));
  for (int i = 0; i < in.label_runs_size(); i += 2) {
    const int32_t label = in.label_runs(i), length = in.label_runs(i + 1);
    if (label != 0 && !ids.contains(label)) return corrupt(absl::StrCat("unknown label ", label));
    if (length <= 0 || static_cast<int64_t>(areas->labels.size()) + length > cells) {
      return corrupt("label runs do not cover the grid");
    }
    areas->labels.insert(areas->labels.end(), static_cast<size_t>(length), label);
  }
  if (static_cast<int64_t>(areas->labels.size()) != cells) {
    return corrupt("label runs do not cover the grid");
  }
  if (in.polygon_begin_size() != in.polygon_rooms_size() + 1 || in.polygon_begin(0) != 0 ||
      2 * static_cast<int64_t>(in.polygon_begin(in.polygon_rooms_size())) != in.polygon_mm_size()) {
    return corrupt("polygon index");
  }
  for (int k = 0; k < in.polygon_rooms_size(); ++k) {
    const int32_t begin = in.polygon_begin(k), end = in.polygon_begin(k + 1);
    if (!ids.contains(in.polygon_rooms(k)) || end < begin ||
        2 * static_cast<int64_t>(end) > in.polygon_mm_size()) {
      return corrupt("polygon index");
    }
    navgraph::RoomPolygon& polygon = areas->polygons.emplace_back();
    polygon.room = navgraph::RoomId(in.polygon_rooms(k));
    for (int32_t v = begin; v < end; ++v) {
      polygon.vertices_m.emplace_back(in.polygon_mm(2 * v) * 1e-3, in.polygon_mm(2 * v + 1) * 1e-3);
    }
  }
  return std::shared_ptr<const navgraph::RoomAreas>(std::move(areas));
}

}  // namespace

std::string SerializeMappingState(const MappingState& state) {
  v1::MappingState proto;
  proto.set_format_version(kMappingFormatVersion);
  proto.set_laser_scans(state.laser_scans);
  proto.set_odometry_readings(state.odometry_readings);
  proto.mutable_pose()->set_x_m(state.pose.x);
  proto.mutable_pose()->set_y_m(state.pose.y);
  proto.mutable_pose()->set_theta_rad(state.pose.theta);
  proto.mutable_trajectory()->Reserve(static_cast<int>(state.trajectory.size()));
  for (size_t i = 0; i < state.trajectory.size(); ++i) {
    const sensors::Pose2& p = state.trajectory[i];
    auto* out = proto.add_trajectory();
    out->set_x_m(p.x);
    out->set_y_m(p.y);
    out->set_theta_rad(p.theta);
  }
  if (state.nav) proto.set_navgraph_state(state.nav->SerializeState());
  proto.set_next_extra_room_id(state.next_extra_room_id);
  if (state.extra_room_areas)
    PutRoomAreas(*state.extra_room_areas, proto.mutable_extra_room_areas());
  if (state.slam_map) PutSlamMap(*state.slam_map, proto.mutable_slam_map());
  return proto.SerializeAsString();
}

// GCC 12 reports -Wfree-nonheap-object inside absl's raw_hash_set (the
// navgraph's hash maps) when the restored builder is moved into the
// optional: a known false positive (the empty-group sentinel is never freed).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wfree-nonheap-object"
absl::StatusOr<MappingState> ParseMappingState(uint32_t format_version, const std::string& blob,
                                               const navgraph::NavGraphOptions& nav_options) {
  MappingState state;
  if (format_version == 0 && blob.empty()) return state;
  if (format_version < 1 || format_version > kMappingFormatVersion) {
    return absl::FailedPreconditionError(absl::StrCat("stored map has format version ",
                                                      format_version, "; this build reads 1..",
                                                      kMappingFormatVersion));
  }
  v1::MappingState proto;
  if (!proto.ParseFromString(blob) || proto.format_version() != format_version) {
    return absl::FailedPreconditionError("stored map is corrupt (cannot parse its state)");
  }
  state.laser_scans = proto.laser_scans();
  state.odometry_readings = proto.odometry_readings();
  state.pose = {proto.pose().x_m(), proto.pose().y_m(), proto.pose().theta_rad()};
  for (const auto& p : proto.trajectory()) {
    state.trajectory.push_back({p.x_m(), p.y_m(), p.theta_rad()});
  }
  state.next_extra_room_id = std::max(proto.next_extra_room_id(), navgraph::kFirstExtraRoomId);
  if (proto.has_extra_room_areas()) {
    auto areas = GetRoomAreas(proto.extra_room_areas(), state.next_extra_room_id);
    if (!areas.ok()) return areas.status();
    state.extra_room_areas = *std::move(areas);
  }
  if (!proto.navgraph_state().empty()) {
    auto nav = navgraph::NavGraphBuilder::Restore(nav_options, proto.navgraph_state());
    if (!nav.ok()) {
      return absl::FailedPreconditionError(absl::StrCat(
          "stored map's navigation graph is corrupt: ", std::string(nav.status().message())));
    }
    state.nav = *std::move(nav);
  }
  if (proto.has_slam_map() && proto.slam_map().nodes_size() > 0) {
    auto map = GetSlamMap(proto.slam_map());
    if (!map.ok()) {
      return absl::FailedPreconditionError(
          absl::StrCat("stored map is corrupt: ", std::string(map.status().message())));
    }
    state.slam_map = *std::move(map);
  }
  return state;
}
#pragma GCC diagnostic pop

}  // namespace seekmap::convert
