#include "core/navgraph/nav_graph.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/check.h"
#include "core/navgraph/text_fields.h"

namespace seekmap::navgraph {
namespace {

uint64_t PairKey(NodeId a, NodeId b) {
  if (b < a) std::swap(a, b);
  return (static_cast<uint64_t>(static_cast<uint32_t>(a.value)) << 32) |
         static_cast<uint32_t>(b.value);
}

bool ParseKind(std::string_view text, NodeKind* kind) {
  for (NodeKind k :
       {NodeKind::kWaypoint, NodeKind::kDoor, NodeKind::kPlace, NodeKind::kFalseDoor}) {
    if (text == NodeKindName(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

bool ParseInt(std::string_view text, int32_t* out) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), *out);
  return ec == std::errc() && ptr == text.data() + text.size();
}

bool ParseDouble(std::string_view text, double* out) {
  // std::from_chars for double is in GCC 11+; strtod needs a terminated copy.
  const std::string copy(text);
  char* end = nullptr;
  *out = std::strtod(copy.c_str(), &end);
  return !copy.empty() && end == copy.c_str() + copy.size() && std::isfinite(*out);
}

absl::Status LineError(int line, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrFormat("navgraph line %d: %s", line, what));
}

}  // namespace

std::string_view NodeKindName(NodeKind kind) {
  switch (kind) {
    case NodeKind::kWaypoint:
      return "waypoint";
    case NodeKind::kDoor:
      return "door";
    case NodeKind::kPlace:
      return "place";
    case NodeKind::kFalseDoor:
      return "false_door";
  }
  return "?";
}

double DoorGeometry::width_m() const { return std::hypot(bx_m - ax_m, by_m - ay_m); }

const Node& NavGraph::node(NodeId id) const {
  SEEKMAP_CHECK(id.valid() && id.value < static_cast<int32_t>(nodes_.size()), "bad node %d",
                id.value);
  return nodes_[id.value];
}

Node& NavGraph::mutable_node(NodeId id) {
  SEEKMAP_CHECK(id.valid() && id.value < static_cast<int32_t>(nodes_.size()), "bad node %d",
                id.value);
  return nodes_[id.value];
}

const std::vector<EdgeId>& NavGraph::incident(NodeId id) const {
  SEEKMAP_CHECK(id.valid() && id.value < static_cast<int32_t>(nodes_.size()), "bad node %d",
                id.value);
  return incident_[id.value];
}

NodeId NavGraph::Other(EdgeId e, NodeId from) const {
  const Edge& edge = edges_[e.value];
  return edge.a == from ? edge.b : edge.a;
}

EdgeId NavGraph::FindEdge(NodeId a, NodeId b) const {
  const auto it = edge_index_.find(PairKey(a, b));
  return it == edge_index_.end() ? EdgeId() : it->second;
}

int NavGraph::CountNodes(NodeKind kind) const {
  int n = 0;
  for (const Node& node : nodes_) n += node.kind == kind ? 1 : 0;
  return n;
}

NodeId NavGraph::AddNode(NodeKind kind, double x_m, double y_m, double theta_rad) {
  Node node;
  node.id = NodeId(static_cast<int32_t>(nodes_.size()));
  node.kind = kind;
  node.x_m = x_m;
  node.y_m = y_m;
  node.theta_rad = theta_rad;
  nodes_.push_back(node);
  incident_.emplace_back();
  return node.id;
}

EdgeId NavGraph::ConnectNodes(NodeId a, NodeId b) {
  SEEKMAP_CHECK(a != b, "self edge at node %d", a.value);
  node(a);
  node(b);
  const uint64_t key = PairKey(a, b);
  auto it = edge_index_.find(key);
  if (it != edge_index_.end()) {
    ++edges_[it->second.value].traversals;
    return it->second;
  }
  Edge edge;
  edge.id = EdgeId(static_cast<int32_t>(edges_.size()));
  edge.a = a < b ? a : b;
  edge.b = a < b ? b : a;
  edge.traversals = 1;
  edges_.push_back(edge);
  incident_[a.value].push_back(edge.id);
  incident_[b.value].push_back(edge.id);
  edge_index_[key] = edge.id;
  return edge.id;
}

void NavGraph::RemoveEdge(EdgeId e) {
  SEEKMAP_CHECK(e.valid() && e.value < static_cast<int32_t>(edges_.size()), "bad edge %d", e.value);
  auto unlink = [&](NodeId n, EdgeId id) {
    std::vector<EdgeId>& list = incident_[n.value];
    list.erase(std::find(list.begin(), list.end(), id));
  };
  const Edge removed = edges_[e.value];
  unlink(removed.a, e);
  unlink(removed.b, e);
  edge_index_.erase(PairKey(removed.a, removed.b));
  const EdgeId last(static_cast<int32_t>(edges_.size()) - 1);
  if (e != last) {
    Edge moved = edges_[last.value];
    for (NodeId n : {moved.a, moved.b}) {
      for (EdgeId& id : incident_[n.value]) {
        if (id == last) id = e;
      }
    }
    moved.id = e;
    edges_[e.value] = moved;
    edge_index_[PairKey(moved.a, moved.b)] = e;
  }
  edges_.pop_back();
}

std::string NavGraph::Serialize() const {
  std::string out = "seekmap_navgraph 1\n";
  for (const Node& n : nodes_) {
    absl::StrAppend(&out, absl::StrFormat("node %d %s %.17g %.17g %.17g %d", n.id.value,
                                          std::string(NodeKindName(n.kind)), n.x_m, n.y_m,
                                          n.theta_rad, n.passages));
    if (n.kind == NodeKind::kDoor || n.kind == NodeKind::kFalseDoor) {
      absl::StrAppend(&out, absl::StrFormat(" %.17g %.17g %.17g %.17g", n.door.ax_m, n.door.ay_m,
                                            n.door.bx_m, n.door.by_m));
    }
    if (n.kind == NodeKind::kPlace) absl::StrAppend(&out, " ", n.name);
    out += '\n';
  }
  for (const Edge& e : edges_) {
    absl::StrAppend(&out, absl::StrFormat("edge %d %d %d %d\n", e.id.value, e.a.value, e.b.value,
                                          e.traversals));
  }
  out += "end\n";
  return out;
}

absl::StatusOr<NavGraph> NavGraph::Parse(std::string_view text) {
  NavGraph graph;
  bool header = false, ended = false;
  int line_no = 0;
  for (std::string_view line : internal::SplitKeepEmpty(text, '\n')) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line[0] == '#') continue;
    if (ended) return LineError(line_no, "content after 'end'");
    const std::vector<std::string_view> f = internal::SplitFields(line);
    if (f.empty()) continue;  // blanks only
    if (!header) {
      if (f.size() != 2 || f[0] != "seekmap_navgraph") {
        return LineError(line_no, "expected header 'seekmap_navgraph 1'");
      }
      if (f[1] != "1") {
        return LineError(line_no, absl::StrCat("unsupported version '", std::string(f[1]),
                                               "' (this build reads 1)"));
      }
      header = true;
      continue;
    }
    if (f[0] == "end") {
      if (f.size() != 1) return LineError(line_no, "'end' takes no fields");
      ended = true;
    } else if (f[0] == "node") {
      if (f.size() < 7) return LineError(line_no, "node needs id kind x y theta passages");
      int32_t id = 0, passages = 0;
      NodeKind kind;
      double x = 0, y = 0, theta = 0;
      if (!ParseInt(f[1], &id)) return LineError(line_no, "bad node id");
      if (id != static_cast<int32_t>(graph.nodes_.size())) {
        return LineError(line_no, absl::StrFormat("node id %d out of order (expected %d)", id,
                                                  graph.nodes_.size()));
      }
      if (!ParseKind(f[2], &kind)) {
        return LineError(line_no, absl::StrCat("unknown node kind '", std::string(f[2]), "'"));
      }
      if (!ParseDouble(f[3], &x) || !ParseDouble(f[4], &y) || !ParseDouble(f[5], &theta)) {
        return LineError(line_no, "bad node coordinates");
      }
      if (!ParseInt(f[6], &passages) || passages < 0) {
        return LineError(line_no, "bad passages count");
      }
      const NodeId nid = graph.AddNode(kind, x, y, theta);
      Node& n = graph.nodes_[nid.value];
      n.passages = passages;
      if (kind == NodeKind::kDoor || kind == NodeKind::kFalseDoor) {
        if (f.size() != 11) return LineError(line_no, "door node needs 4 jamb coordinates");
        if (!ParseDouble(f[7], &n.door.ax_m) || !ParseDouble(f[8], &n.door.ay_m) ||
            !ParseDouble(f[9], &n.door.bx_m) || !ParseDouble(f[10], &n.door.by_m)) {
          return LineError(line_no, "bad door jamb coordinates");
        }
      } else if (kind == NodeKind::kPlace) {
        if (f.size() < 8) return LineError(line_no, "place node needs a name");
        // The name is the rest of the line after the 7th field.
        const size_t start = static_cast<size_t>(f[7].data() - line.data());
        n.name = std::string(line.substr(start));
      } else if (f.size() != 7) {
        return LineError(line_no, "waypoint node takes 6 fields");
      }
    } else if (f[0] == "edge") {
      if (f.size() != 5) return LineError(line_no, "edge needs id a b traversals");
      int32_t id = 0, a = 0, b = 0, traversals = 0;
      if (!ParseInt(f[1], &id) || !ParseInt(f[2], &a) || !ParseInt(f[3], &b) ||
          !ParseInt(f[4], &traversals) || traversals < 1) {
        return LineError(line_no, "bad edge field");
      }
      if (id != static_cast<int32_t>(graph.edges_.size())) {
        return LineError(line_no, absl::StrFormat("edge id %d out of order (expected %d)", id,
                                                  graph.edges_.size()));
      }
      const int32_t n = static_cast<int32_t>(graph.nodes_.size());
      if (a < 0 || b < 0 || a >= n || b >= n) {
        return LineError(line_no, absl::StrFormat("edge %d refers to unknown node", id));
      }
      if (a == b) return LineError(line_no, absl::StrFormat("edge %d is a self loop", id));
      if (graph.FindEdge(NodeId(a), NodeId(b)).valid()) {
        return LineError(line_no, absl::StrFormat("edge %d duplicates an earlier edge", id));
      }
      const EdgeId e = graph.ConnectNodes(NodeId(a), NodeId(b));
      graph.edges_[e.value].traversals = traversals;
    } else {
      return LineError(line_no, absl::StrCat("unknown record '", std::string(f[0]), "'"));
    }
  }
  if (!header) return absl::InvalidArgumentError("navgraph: empty input (no header)");
  if (!ended) return absl::InvalidArgumentError("navgraph: truncated (no 'end' line)");
  return graph;
}

}  // namespace seekmap::navgraph
