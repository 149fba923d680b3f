#include "core/navgraph/nav_graph_builder.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/check.h"
#include "core/navgraph/text_fields.h"

namespace seekmap::navgraph {
namespace {

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Proper intersection of segments p0-p1 and q0-q1.
bool SegmentsIntersect(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                       const Eigen::Vector2d& q0, const Eigen::Vector2d& q1) {
  const Eigen::Vector2d r = p1 - p0, s = q1 - q0;
  const double d1 = Cross(r, q0 - p0), d2 = Cross(r, q1 - p0);
  const double d3 = Cross(s, p0 - q0), d4 = Cross(s, p1 - q0);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

Eigen::Vector2d Pos(const Node& n) { return {n.x_m, n.y_m}; }

}  // namespace

absl::Status NavGraphOptions::Validate() const {
  auto bad = [](const char* field, const char* what) {
    return absl::InvalidArgumentError(absl::StrCat("navgraph.", field, " ", what));
  };
  if (!(node_spacing_m > 0.0)) return bad("node_spacing_m", "must be > 0");
  if (!(min_node_spacing_m > 0.0 && min_node_spacing_m <= node_spacing_m)) {
    return bad("min_node_spacing_m", "must be in (0, node_spacing_m]");
  }
  if (!(door_region_radius_m > 0.0)) return bad("door_region_radius_m", "must be > 0");
  if (!(door_merge_distance_m >= 0.0)) return bad("door_merge_distance_m", "must be >= 0");
  if (!(door_crossing_extension_m >= 0.0)) {
    return bad("door_crossing_extension_m", "must be >= 0");
  }
  if (!(visibility_tolerance_m >= 0.0)) return bad("visibility_tolerance_m", "must be >= 0");
  if (!(switch_hysteresis_m >= 0.0)) return bad("switch_hysteresis_m", "must be >= 0");
  if (!(opening_memory_m >= 0.0)) return bad("opening_memory_m", "must be >= 0");
  return door.Validate();
}

NavGraphBuilder::NavGraphBuilder(const NavGraphOptions& options)
    : options_(options), detector_(options.door) {
  const absl::Status status = options.Validate();
  SEEKMAP_CHECK(status.ok(), "%s", std::string(status.message()).c_str());
}

NavGraphBuilder::Visibility NavGraphBuilder::VisibilityOf(const Eigen::Vector2d& point,
                                                          const Rigid2& laser_pose,
                                                          const sensors::LaserScan* scan) const {
  if (scan == nullptr || scan->ranges_m.empty() || scan->angle_increment_rad <= 0.0) {
    return Visibility::kUnknown;
  }
  const Eigen::Vector2d local = laser_pose.Inverse() * point;
  const double distance = local.norm();
  const double angle = std::atan2(local.y(), local.x());
  const double index = (angle - scan->angle_min_rad) / scan->angle_increment_rad;
  const int n = static_cast<int>(scan->ranges_m.size());
  const int i = static_cast<int>(std::lround(index));
  if (index < -0.5 || i >= n) return Visibility::kUnknown;
  double reach = 0.0;
  for (int j = std::max(0, i - 1); j <= std::min(n - 1, i + 1); ++j) {
    reach = std::max(reach, static_cast<double>(scan->ranges_m[j]));
  }
  return reach + options_.visibility_tolerance_m >= distance ? Visibility::kVisible
                                                             : Visibility::kBlocked;
}

bool NavGraphBuilder::CrossesDoor(const Eigen::Vector2d& from, const Node& to) const {
  const Eigen::Vector2d p1 = Pos(to);
  const double reach = (p1 - from).norm() + 2.0;
  for (const Node& d : graph_.nodes()) {
    if (!d.IsDoor() || d.id == to.id) continue;
    const Eigen::Vector2d c = Pos(d);
    if ((c - from).norm() > reach) continue;
    Eigen::Vector2d a(d.door.ax_m, d.door.ay_m), b(d.door.bx_m, d.door.by_m);
    const Eigen::Vector2d u = (b - a).normalized() * options_.door_crossing_extension_m;
    if (SegmentsIntersect(from, p1, a - u, b + u)) return true;
  }
  return false;
}

bool NavGraphBuilder::ThroughOpening(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const {
  // The line of sight passes a gap between a return on its left and one on
  // its right: the narrowest such gap it crosses near the robot (first kNear
  // metres) and farther on. An opening is a gap farther on that is narrower
  // than a door and than kOpeningShare of the one at the robot (a narrow
  // corridor the robot drives along is no opening).
  constexpr double kNear = 0.3;
  constexpr double kOpeningShare = 0.7;
  const double length = (to - from).norm();
  if (length < 1e-6) return false;
  const Eigen::Vector2d u = (to - from) / length;
  const Eigen::Vector2d v(-u.y(), u.x());
  const double max_width = options_.door.max_door_width_m;
  std::vector<Eigen::Vector2d> left, right;  // (t, s) in the segment's frame
  for (const auto& [travel, q] : recent_points_) {
    const Eigen::Vector2d rel = q - from;
    const double t = rel.dot(u), s = rel.dot(v);
    if (t < -max_width || t > length + max_width || std::abs(s) > max_width) continue;
    (s > 0.0 ? left : right).emplace_back(t, s);
  }
  double here = std::numeric_limits<double>::infinity();
  double ahead = here;
  for (const Eigen::Vector2d& l : left) {
    for (const Eigen::Vector2d& r : right) {
      const double w = (l - r).norm();
      if (w >= here && w >= ahead) continue;
      // Where the line l-r crosses the line of sight (s = 0).
      const double t = r.x() + (l.x() - r.x()) * (-r.y()) / (l.y() - r.y());
      if (t < 0.0 || t > length) continue;
      if (t < kNear) {
        here = std::min(here, w);
      } else {
        ahead = std::min(ahead, w);
      }
    }
  }
  return ahead < max_width && ahead < kOpeningShare * here;
}

void NavGraphBuilder::MoveTo(NodeId node) {
  if (node == current_) return;
  if (current_.valid()) {
    const size_t edges_before = graph_.edges().size();
    graph_.ConnectNodes(current_, node);
    if (graph_.edges().size() != edges_before) {
      const NodeId pending = graph_.node(node).IsDoor() ? node : NodeId();
      false_doors_ += DropFalseDoors(&graph_, pending);
    }
  }
  current_ = node;
}

void NavGraphBuilder::HandleDoor(const DoorObservation& door) {
  for (const Node& n : graph_.nodes()) {
    if (n.kind != NodeKind::kDoor && n.kind != NodeKind::kFalseDoor) continue;
    if ((Pos(n) - door.centre).norm() > options_.door_merge_distance_m) continue;
    if (n.kind == NodeKind::kDoor && n.id != current_) {
      ++graph_.mutable_node(n.id).passages;
      MoveTo(n.id);
    }
    return;  // a refuted door stays refuted
  }
  const NodeId id = graph_.AddNode(NodeKind::kDoor, door.centre.x(), door.centre.y(),
                                   std::atan2(door.direction.y(), door.direction.x()));
  Node& node = graph_.mutable_node(id);
  node.door = door.jambs;
  node.passages = 1;
  // Earlier moves across this door (made when the detector missed it) now
  // go through it: u - v becomes u - door - v.
  const Eigen::Vector2d a(door.jambs.ax_m, door.jambs.ay_m), b(door.jambs.bx_m, door.jambs.by_m);
  const Eigen::Vector2d ext = (b - a).normalized() * options_.door_crossing_extension_m;
  for (size_t i = graph_.edges().size(); i-- > 0;) {
    const Edge e = graph_.edges()[i];
    if (!SegmentsIntersect(Pos(graph_.node(e.a)), Pos(graph_.node(e.b)), a - ext, b + ext)) {
      continue;
    }
    graph_.RemoveEdge(e.id);
    graph_.ConnectNodes(e.a, id);
    graph_.ConnectNodes(id, e.b);
  }
  MoveTo(id);
}

void NavGraphBuilder::AddPose(double /*time_s*/, const Rigid2& pose,
                              const sensors::LaserScan* scan) {
  Rigid2 laser_pose = pose;
  if (scan != nullptr && scan->has_poses) {
    const Rigid2 robot{scan->robot_pose.x, scan->robot_pose.y, scan->robot_pose.theta};
    const Rigid2 laser{scan->laser_pose.x, scan->laser_pose.y, scan->laser_pose.theta};
    laser_pose = pose * Between(robot, laser);
  }
  const Eigen::Vector2d p = pose.translation();
  if (options_.opening_check) {
    // Returns of the last opening_memory_m of travel: every second beam of
    // a scan each kStoreStep metres of travel, up to `reach` away (a node's
    // region plus a door's width).
    constexpr double kStoreStep = 0.05;
    const double reach = options_.node_spacing_m + options_.door.max_door_width_m;
    if (have_last_position_) travel_m_ += (p - last_position_).norm();
    while (!recent_points_.empty() &&
           recent_points_.front().first < travel_m_ - options_.opening_memory_m) {
      recent_points_.pop_front();
    }
    if (scan != nullptr && travel_m_ - stored_travel_m_ >= kStoreStep) {
      stored_travel_m_ = travel_m_;
      for (size_t i = 0; i < scan->ranges_m.size(); i += 2) {
        const double r = scan->ranges_m[i];
        if (!(r > 0.0) || r >= scan->max_range_m || r > reach) continue;
        const double a = scan->angle_min_rad + static_cast<double>(i) * scan->angle_increment_rad;
        recent_points_.emplace_back(travel_m_,
                                    laser_pose * Eigen::Vector2d(r * std::cos(a), r * std::sin(a)));
      }
    }
  }
  // Crossing a known door's jamb line is passing it, whether or not the
  // detector recognises the passage this time.
  if (have_last_position_ && current_.valid()) {
    for (const Node& d : graph_.nodes()) {
      if (!d.IsDoor() || d.id == current_) continue;
      const Eigen::Vector2d a(d.door.ax_m, d.door.ay_m), b(d.door.bx_m, d.door.by_m);
      const Eigen::Vector2d u = (b - a).normalized() * options_.door_crossing_extension_m;
      if (SegmentsIntersect(last_position_, p, a - u, b + u)) {
        ++graph_.mutable_node(d.id).passages;
        MoveTo(d.id);
        break;
      }
    }
  }
  have_last_position_ = true;
  last_position_ = p;
  if (scan != nullptr && options_.detect_doors) {
    if (const std::optional<DoorObservation> door = detector_.AddScan(laser_pose, *scan)) {
      HandleDoor(*door);
    }
    // Inside a possible doorway: no node yet, the passage decides.
    if (detector_.in_passage()) return;
  }
  if (!current_.valid() && graph_.nodes().empty()) {
    current_ = graph_.AddNode(NodeKind::kWaypoint, p.x(), p.y(), pose.theta);
    return;
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  NodeId best_visible, best_unknown;
  double best_visible_d = kInf, best_unknown_d = kInf, current_d = kInf;
  bool current_ok = false;
  for (const Node& n : graph_.nodes()) {
    if (n.kind == NodeKind::kPlace) continue;
    const double d = (Pos(n) - p).norm();
    const double radius = n.IsDoor() ? options_.door_region_radius_m : options_.node_spacing_m;
    if (d > radius) continue;
    if (CrossesDoor(p, n)) continue;
    const Visibility v = VisibilityOf(Pos(n), laser_pose, scan);
    if (n.id == current_) {
      current_ok = v != Visibility::kBlocked;
      current_d = d;
    }
    // Without a scan nothing is known: every node counts as visible.
    if ((v == Visibility::kVisible || scan == nullptr) && d < best_visible_d) {
      best_visible = n.id;
      best_visible_d = d;
    } else if (v == Visibility::kUnknown && d < best_unknown_d) {
      best_unknown = n.id;
      best_unknown_d = d;
    }
  }
  // A node seen through an opening the robot has not passed is no move.
  const auto unpassed = [&](NodeId id) {
    return options_.opening_check && id.valid() && id != current_ &&
           (Pos(graph_.node(id)) - p).norm() > options_.min_node_spacing_m &&
           ThroughOpening(p, Pos(graph_.node(id)));
  };
  if (current_ok) {
    if (best_visible.valid() && best_visible_d + options_.switch_hysteresis_m < current_d &&
        !unpassed(best_visible)) {
      MoveTo(best_visible);
    }
    return;
  }
  if (unpassed(best_visible)) best_visible = NodeId();
  if (best_visible.valid()) {
    MoveTo(best_visible);
  } else if (best_unknown.valid() && best_unknown_d <= options_.min_node_spacing_m) {
    MoveTo(best_unknown);
  } else {
    MoveTo(graph_.AddNode(NodeKind::kWaypoint, p.x(), p.y(), pose.theta));
  }
}

NodeId NavGraphBuilder::FindPlace(std::string_view name) const {
  for (const Node& n : graph_.nodes()) {
    if (n.kind == NodeKind::kPlace && n.name == name) return n.id;
  }
  return NodeId();
}

NodeId NavGraphBuilder::AddPlace(const std::string& name, const Rigid2& pose) {
  SEEKMAP_CHECK(!name.empty() && name.find('\n') == std::string::npos,
                "place names are non-empty single lines");
  NodeId id = FindPlace(name);
  if (!id.valid()) {
    id = graph_.AddNode(NodeKind::kPlace, pose.x, pose.y, pose.theta);
    graph_.mutable_node(id).name = name;
  } else {
    Node& n = graph_.mutable_node(id);
    n.x_m = pose.x;
    n.y_m = pose.y;
    n.theta_rad = pose.theta;
    // Moved: linked anew, to the waypoint nearest its new pose.
    while (!graph_.incident(id).empty()) graph_.RemoveEdge(graph_.incident(id).front());
  }
  if (graph_.incident(id).empty()) {
    NodeId nearest;
    double best = std::numeric_limits<double>::infinity();
    for (const Node& n : graph_.nodes()) {
      if (n.IsDoor() || n.kind == NodeKind::kPlace) continue;
      const double d = std::hypot(n.x_m - pose.x, n.y_m - pose.y);
      if (d < best) {
        best = d;
        nearest = n.id;
      }
    }
    if (nearest.valid()) graph_.ConnectNodes(id, nearest);
  }
  return id;
}

RoomPartition NavGraphBuilder::rooms() {
  last_rooms_ = PartitionRooms(graph_, last_rooms_);
  return last_rooms_;
}

std::string NavGraphBuilder::SerializeState() const {
  std::string out = "seekmap_navgraph_state 1\n";
  absl::StrAppend(&out, "next_room ", last_rooms_.next_room_id, "\n");
  for (size_t i = 0; i < last_rooms_.room_of_node.size(); ++i) {
    if (last_rooms_.room_of_node[i].valid()) {
      absl::StrAppend(&out, "room_of ", i, " ", last_rooms_.room_of_node[i].value, "\n");
    }
  }
  out += "graph\n";
  out += graph_.Serialize();
  return out;
}

absl::StatusOr<NavGraphBuilder> NavGraphBuilder::Restore(const NavGraphOptions& options,
                                                         std::string_view state) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  NavGraphBuilder builder(options);
  const size_t graph_at = state.find("\ngraph\n");
  if (state.substr(0, state.find('\n')) != "seekmap_navgraph_state 1") {
    return absl::InvalidArgumentError(
        "navgraph state line 1: expected header 'seekmap_navgraph_state 1'");
  }
  if (graph_at == std::string_view::npos) {
    return absl::InvalidArgumentError("navgraph state: truncated (no 'graph' line)");
  }
  const std::string_view head = state.substr(0, graph_at + 1);
  // The head first (its line numbers are the file's), then the graph.
  struct RoomOf {
    int line;
    int32_t node, room;
  };
  std::vector<RoomOf> room_of;
  RoomPartition rooms;
  int line_no = 0;
  for (std::string_view line : internal::SplitKeepEmpty(head, '\n')) {
    ++line_no;
    if (line_no == 1 || line.empty()) continue;
    const std::vector<std::string_view> f = internal::SplitFields(line);
    auto parse = [](std::string_view t, int32_t* v) {
      const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), *v);
      return ec == std::errc() && ptr == t.data() + t.size();
    };
    int32_t a = 0, b = 0;
    if (f.size() == 2 && f[0] == "next_room" && parse(f[1], &a) && a >= 1) {
      rooms.next_room_id = a;
    } else if (f.size() == 3 && f[0] == "room_of" && parse(f[1], &a) && parse(f[2], &b) && a >= 0 &&
               b >= 1 && b < INT32_MAX) {
      room_of.push_back({line_no, a, b});
    } else {
      return absl::InvalidArgumentError(absl::StrFormat(
          "navgraph state line %d: expected 'next_room N' or 'room_of NODE ROOM'", line_no));
    }
  }
  absl::StatusOr<NavGraph> graph = NavGraph::Parse(state.substr(graph_at + 7));
  if (!graph.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("navgraph state (graph starts after line ",
                                                   line_no,
                                                   "): ", std::string(graph.status().message())));
  }
  rooms.room_of_node.assign(graph->nodes().size(), RoomId());
  for (const RoomOf& r : room_of) {
    if (r.node >= static_cast<int32_t>(rooms.room_of_node.size())) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "navgraph state line %d: room_of refers to unknown node %d", r.line, r.node));
    }
    rooms.room_of_node[r.node] = RoomId(r.room);
    rooms.next_room_id = std::max(rooms.next_room_id, r.room + 1);
  }
  builder.graph_ = *std::move(graph);
  builder.last_rooms_ = rooms;
  builder.last_rooms_ = PartitionRooms(builder.graph_, rooms);
  return builder;
}

}  // namespace seekmap::navgraph
