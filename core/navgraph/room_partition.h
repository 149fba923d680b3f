// Rooms from the navigation graph (the seed's method): door nodes split the
// graph; a room is a connected component of the non-door nodes (waypoints,
// places, refuted doors) over edges between non-door nodes.
//
// Stable ids: PartitionRooms takes the previous partition. Old room ids are
// handed out in ascending order (oldest first); each goes to the new
// component that holds most of that old room's nodes, if that component has
// no id yet. So a room that grows keeps its id, a split keeps the id on the
// larger part, and a merge keeps the oldest id of the merged rooms. A
// component without an old id gets a fresh one (ids are never reused).
#ifndef SEEKMAP_CORE_NAVGRAPH_ROOM_PARTITION_H_
#define SEEKMAP_CORE_NAVGRAPH_ROOM_PARTITION_H_

#include <cstdint>
#include <vector>

#include "core/navgraph/ids.h"
#include "core/navgraph/nav_graph.h"

namespace seekmap::navgraph {

struct Room {
  RoomId id;
  std::vector<NodeId> nodes;  // ascending
  std::vector<NodeId> doors;  // door nodes adjacent to the room, ascending
};

// Value type.
struct RoomPartition {
  std::vector<Room> rooms;           // ascending id
  std::vector<RoomId> room_of_node;  // indexed by node id; invalid for doors
  int32_t next_room_id = 1;

  RoomId RoomOfNode(NodeId node) const;
  const Room* FindRoom(RoomId id) const;
};

RoomPartition PartitionRooms(const NavGraph& graph, const RoomPartition& previous);

// The seed's consistency rule: a door whose non-door neighbours all lie in
// one room does not separate anything (the robot got around it without
// passing it, or passed it and turned back), so it was false: it becomes a
// kFalseDoor (a waypoint). Repeats until no door is false. Returns how many
// doors were dropped. `pending` (e.g. the door the robot is standing in,
// whose far side has no node yet) is left alone.
int DropFalseDoors(NavGraph* graph, NodeId pending = NodeId());

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_ROOM_PARTITION_H_
