// The navigation graph: waypoint nodes laid along the robot's path, door
// nodes at narrow openings it passed, named places, and edges for every move
// of the robot between node regions. Built by NavGraphBuilder; plain data
// plus a versioned text serialisation so that the daemon can persist it.
//
// Frame: the map frame of the poses given to the builder, metres, radians.
#ifndef SEEKMAP_CORE_NAVGRAPH_NAV_GRAPH_H_
#define SEEKMAP_CORE_NAVGRAPH_NAV_GRAPH_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"
#include "core/navgraph/ids.h"

namespace seekmap::navgraph {

enum class NodeKind : uint8_t {
  kWaypoint,   // laid along the path
  kDoor,       // a door hypothesis (splits rooms)
  kPlace,      // a named place added through the API (charger, "sofa")
  kFalseDoor,  // a door hypothesis refuted by a loop; behaves as a waypoint
};
std::string_view NodeKindName(NodeKind kind);

// A door opening: the two jamb points seen by the laser, map frame.
struct DoorGeometry {
  double ax_m = 0.0, ay_m = 0.0;  // one jamb
  double bx_m = 0.0, by_m = 0.0;  // the other
  double width_m() const;
};

struct Node {
  NodeId id;
  NodeKind kind = NodeKind::kWaypoint;
  double x_m = 0.0;
  double y_m = 0.0;
  double theta_rad = 0.0;
  std::string name;   // kPlace only; no newline
  DoorGeometry door;  // kDoor and kFalseDoor only
  // Door nodes: how often the robot passed through. Others: 0.
  int32_t passages = 0;

  bool IsDoor() const { return kind == NodeKind::kDoor; }
};

struct Edge {
  EdgeId id;
  NodeId a, b;  // a < b
  // How often the robot moved between the two regions.
  int32_t traversals = 0;
};

// Thread-compatible value type.
class NavGraph {
 public:
  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<Edge>& edges() const { return edges_; }
  const Node& node(NodeId id) const;  // CHECKs the id
  // Edge ids incident to `id`.
  const std::vector<EdgeId>& incident(NodeId id) const;
  // The other end of edge `e` seen from `from`.
  NodeId Other(EdgeId e, NodeId from) const;
  // The edge between a and b, or an invalid id.
  EdgeId FindEdge(NodeId a, NodeId b) const;
  int CountNodes(NodeKind kind) const;

  NodeId AddNode(NodeKind kind, double x_m, double y_m, double theta_rad);
  // Adds or re-traverses the edge a-b (a != b, both valid); returns it.
  EdgeId ConnectNodes(NodeId a, NodeId b);
  Node& mutable_node(NodeId id);
  // Removes edge `e`; the last edge takes its id (edge ids are positions).
  void RemoveEdge(EdgeId e);

  // Text format, version 1 (one record per line, '#' comments):
  //   seekmap_navgraph 1
  //   node <id> <waypoint|door|place|false_door> <x> <y> <theta> <passages>
  //        [<ax> <ay> <bx> <by>   (door and false_door)]  [<name...> (place)]
  //   edge <id> <a> <b> <traversals>
  //   end
  // Ids must be dense and in order. Doubles are written with 17 digits, so
  // a round trip is exact.
  std::string Serialize() const;
  // InvalidArgument naming the line number and what was wrong.
  static absl::StatusOr<NavGraph> Parse(std::string_view text);

 private:
  std::vector<Node> nodes_;
  std::vector<Edge> edges_;
  std::vector<std::vector<EdgeId>> incident_;
  absl::flat_hash_map<uint64_t, EdgeId> edge_index_;
};

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_NAV_GRAPH_H_
