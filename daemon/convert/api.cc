#include "daemon/convert/api.h"

#include <algorithm>

namespace seekmap::convert {

void ToProto(const sensors::Pose2& pose, v1::Pose2D* out) {
  out->set_x_m(pose.x);
  out->set_y_m(pose.y);
  out->set_theta_rad(pose.theta);
}

void ToProto(const Rigid2& pose, v1::Pose2D* out) {
  out->set_x_m(pose.x);
  out->set_y_m(pose.y);
  out->set_theta_rad(pose.theta);
}

Rigid2 FromProto(const v1::Pose2D& pose) { return {pose.x_m(), pose.y_m(), pose.theta_rad()}; }

void ToProto(int64_t unix_us, google::protobuf::Timestamp* out) {
  out->set_seconds(unix_us / 1000000);
  out->set_nanos(static_cast<int32_t>((unix_us % 1000000) * 1000));
}

void ToProto(const store::MapRecord& m, v1::MapInfo* out) {
  out->set_name(m.name);
  ToProto(m.created_at_us, out->mutable_created_at());
  ToProto(m.updated_at_us, out->mutable_updated_at());
  out->set_format_version(m.format_version);
  out->set_size_bytes(m.size_bytes);
  out->set_laser_scans(m.laser_scans);
  out->set_active(m.active);
}

void ToProto(const store::ObjectRecord& o, v1::Object* out) {
  out->set_object_id(o.object_id);
  out->set_name(o.name);
  ToProto(o.created_at_us, out->mutable_created_at());
  out->set_model_version(o.model_version);
  out->set_model_bytes(o.model_bytes);
  out->set_thumbnail_png(o.thumbnail_png);
  out->set_mask_png(o.mask_png);
}

namespace {

v1::SourceState ToProto(drivers::StreamState s) {
  switch (s) {
    case drivers::StreamState::kIdle:
      return v1::SOURCE_STATE_IDLE;
    case drivers::StreamState::kRunning:
      return v1::SOURCE_STATE_RUNNING;
    case drivers::StreamState::kFinished:
      return v1::SOURCE_STATE_FINISHED;
    case drivers::StreamState::kFailed:
      return v1::SOURCE_STATE_FAILED;
  }
  return v1::SOURCE_STATE_UNSPECIFIED;
}

}  // namespace

void ToProto(const std::string& kind, const drivers::StreamStatus& s, v1::SourceStatus* out) {
  out->set_kind(kind);
  out->set_description(s.description);
  out->set_state(ToProto(s.state));
  out->set_progress(s.fraction);
  out->set_messages(s.messages);
  out->set_laser_scans(s.laser_scans);
  out->set_odometry_readings(s.odometry_readings);
  out->set_skipped_lines(s.skipped);
  out->set_speed(s.speed);
  out->set_log_time_s(s.time_s);
  out->set_log_duration_s(s.duration_s);
  out->set_error(s.error);
}

void ToProto(const runtime::LoopStats& loop, v1::LoopStatus* out) {
  out->set_name(loop.name);
  out->set_period_us(static_cast<uint64_t>(loop.period.count()));
  out->set_last_latency_us(loop.last_latency_us);
  out->set_max_latency_us(loop.max_latency_us);
  out->set_cycles(loop.cycles);
  out->set_deadline_misses(loop.deadline_misses);
  out->set_healthy(loop.healthy);
}

v1::MappingMode ToProto(runtime::MappingMode mode) {
  switch (mode) {
    case runtime::MappingMode::kMapping:
      return v1::MAPPING_MODE_MAPPING;
    case runtime::MappingMode::kLocalizing:
      return v1::MAPPING_MODE_LOCALIZING;
    case runtime::MappingMode::kOdometry:
      return v1::MAPPING_MODE_ODOMETRY;
    case runtime::MappingMode::kExtending:
      return v1::MAPPING_MODE_EXTENDING;
  }
  return v1::MAPPING_MODE_UNSPECIFIED;
}

void ToProto(const mapping::MapConsistency& c, size_t nodes, v1::MapConsistency* out) {
  out->set_evaluated(true);
  out->set_contradiction_ratio(c.contradiction_ratio);
  out->set_tested_endpoints(c.agreeing + c.contradicting);
  out->set_worst_block_ratio(c.worst_block >= 0 ? c.worst_block_ratio : 0.0);
  out->set_worst_block_start_s(c.worst_block >= 0 ? c.worst_block_offset_s : 0.0);
  out->set_nodes(nodes);
}

void ToRoom(uint64_t room_id, const std::string& label, const runtime::MapProducts& products,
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

void ToNavGraph(const runtime::MapProducts& products, v1::NavGraph* out) {
  for (const navgraph::Node& n : products.graph.nodes()) {
    v1::NavNode* node = out->add_nodes();
    node->set_node_id(static_cast<uint64_t>(n.id.value));
    node->mutable_pose()->set_x_m(n.x_m);
    node->mutable_pose()->set_y_m(n.y_m);
    node->mutable_pose()->set_theta_rad(n.theta_rad);
    const navgraph::RoomId room = products.rooms.RoomOfNode(n.id);
    node->set_room_id(room.valid() ? static_cast<uint64_t>(room.value) : 0);
    node->set_door(n.IsDoor());
    if (n.IsDoor()) node->set_door_width_m(n.door.width_m());
    if (n.kind == navgraph::NodeKind::kPlace) {
      v1::Place* place = out->add_places();
      place->set_name(n.name);
      *place->mutable_pose() = node->pose();
      place->set_node_id(node->node_id());
      place->set_room_id(node->room_id());
    }
  }
  for (const navgraph::Edge& e : products.graph.edges()) {
    v1::NavEdge* edge = out->add_edges();
    edge->set_from_node_id(static_cast<uint64_t>(e.a.value));
    edge->set_to_node_id(static_cast<uint64_t>(e.b.value));
    edge->set_traversals(static_cast<uint32_t>(e.traversals));
  }
  out->set_dropped_doors(static_cast<uint32_t>(products.dropped_doors));
}

void ToProto(const vision::Hypothesis& h, v1::Hypothesis* out) {
  out->set_x(h.x);
  out->set_y(h.y);
  out->set_score(h.score);
}

void ToProto(const runtime::ObjectDetectionResult& r, v1::ObjectDetection* out) {
  out->set_object_id(r.object_id);
  out->set_name(r.name);
  for (const auto& h : r.hypotheses) ToProto(h, out->add_hypotheses());
  ToProto(r.strongest, out->mutable_strongest());
  out->set_threshold(r.threshold);
  out->set_verified(r.verified);
  out->set_sift_matches(static_cast<uint32_t>(r.sift_matches));
  out->set_verified_x(r.verified_x);
  out->set_verified_y(r.verified_y);
  out->set_vote_matrix_png(r.vote_matrix_png);
}

void ToProto(const runtime::TaughtObject& taught, v1::TeachObjectResponse* out) {
  const vision::TeachingResult& seg = taught.segmentation;
  out->set_threshold(static_cast<uint32_t>(std::max(seg.threshold, 0)));
  out->set_mask_pixels(static_cast<uint64_t>(seg.mask_pixels));
  out->set_bbox_x(static_cast<uint32_t>(seg.bounding_box.x));
  out->set_bbox_y(static_cast<uint32_t>(seg.bounding_box.y));
  out->set_bbox_width(static_cast<uint32_t>(seg.bounding_box.width));
  out->set_bbox_height(static_cast<uint32_t>(seg.bounding_box.height));
  out->set_clusters(static_cast<uint32_t>(taught.clusters));
  out->set_sift_keypoints(static_cast<uint32_t>(taught.sift_keypoints));
}

}  // namespace seekmap::convert
