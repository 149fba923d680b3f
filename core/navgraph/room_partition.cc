#include "core/navgraph/room_partition.h"

#include <algorithm>
#include <vector>

#include "absl/container/flat_hash_map.h"

namespace seekmap::navgraph {
namespace {

// Component index per node (-1 for doors), numbered in order of the
// smallest node id.
std::vector<int> Components(const NavGraph& graph, int* count) {
  const int n = static_cast<int>(graph.nodes().size());
  std::vector<int> comp(n, -1);
  std::vector<NodeId> stack;
  *count = 0;
  for (int i = 0; i < n; ++i) {
    if (comp[i] >= 0 || graph.nodes()[i].IsDoor()) continue;
    comp[i] = *count;
    stack.assign(1, NodeId(i));
    while (!stack.empty()) {
      const NodeId u = stack.back();
      stack.pop_back();
      for (EdgeId e : graph.incident(u)) {
        const NodeId v = graph.Other(e, u);
        if (comp[v.value] >= 0 || graph.node(v).IsDoor()) continue;
        comp[v.value] = *count;
        stack.push_back(v);
      }
    }
    ++*count;
  }
  return comp;
}

}  // namespace

RoomId RoomPartition::RoomOfNode(NodeId node) const {
  if (!node.valid() || node.value >= static_cast<int32_t>(room_of_node.size())) return RoomId();
  return room_of_node[node.value];
}

const Room* RoomPartition::FindRoom(RoomId id) const {
  const auto it = std::lower_bound(rooms.begin(), rooms.end(), id,
                                   [](const Room& r, RoomId v) { return r.id < v; });
  return it != rooms.end() && it->id == id ? &*it : nullptr;
}

RoomPartition PartitionRooms(const NavGraph& graph, const RoomPartition& previous) {
  int count = 0;
  const std::vector<int> comp = Components(graph, &count);
  // overlap[old id] -> per component node counts.
  absl::flat_hash_map<int32_t, absl::flat_hash_map<int, int>> overlap;
  for (size_t i = 0; i < comp.size() && i < previous.room_of_node.size(); ++i) {
    const RoomId old = previous.room_of_node[i];
    if (old.valid() && comp[i] >= 0) ++overlap[old.value][comp[i]];
  }
  std::vector<int32_t> old_ids;
  for (const auto& [id, counts] : overlap) old_ids.push_back(id);
  std::sort(old_ids.begin(), old_ids.end());
  std::vector<RoomId> comp_id(count);
  for (int32_t old : old_ids) {
    int best = -1, best_count = 0;
    for (const auto& [c, k] : overlap[old]) {
      if (k > best_count || (k == best_count && c < best)) {
        best = c;
        best_count = k;
      }
    }
    if (best >= 0 && !comp_id[best].valid()) comp_id[best] = RoomId(old);
  }
  RoomPartition out;
  out.next_room_id = std::max<int32_t>(previous.next_room_id, 1);
  for (RoomId& id : comp_id) {
    if (!id.valid()) id = RoomId(out.next_room_id++);
  }
  out.room_of_node.assign(graph.nodes().size(), RoomId());
  absl::flat_hash_map<int32_t, size_t> index;
  std::vector<RoomId> sorted = comp_id;
  std::sort(sorted.begin(), sorted.end());
  for (RoomId id : sorted) {
    index[id.value] = out.rooms.size();
    out.rooms.push_back(Room{id, {}, {}});
  }
  for (size_t i = 0; i < comp.size(); ++i) {
    if (comp[i] < 0) continue;
    const RoomId id = comp_id[comp[i]];
    out.room_of_node[i] = id;
    out.rooms[index[id.value]].nodes.push_back(NodeId(static_cast<int32_t>(i)));
  }
  for (const Node& n : graph.nodes()) {
    if (!n.IsDoor()) continue;
    for (EdgeId e : graph.incident(n.id)) {
      const RoomId r = out.room_of_node[graph.Other(e, n.id).value];
      if (!r.valid()) continue;
      std::vector<NodeId>& doors = out.rooms[index[r.value]].doors;
      if (std::find(doors.begin(), doors.end(), n.id) == doors.end()) doors.push_back(n.id);
    }
  }
  for (Room& r : out.rooms) std::sort(r.doors.begin(), r.doors.end());
  return out;
}

int DropFalseDoors(NavGraph* graph, NodeId pending) {
  int dropped = 0;
  for (bool changed = true; changed;) {
    changed = false;
    int count = 0;
    const std::vector<int> comp = Components(*graph, &count);
    for (const Node& n : graph->nodes()) {
      if (!n.IsDoor() || n.id == pending) continue;
      int first = -1;
      bool separates = false;
      for (EdgeId e : graph->incident(n.id)) {
        const int c = comp[graph->Other(e, n.id).value];
        if (c < 0) continue;
        if (first < 0) {
          first = c;
        } else if (c != first) {
          separates = true;
          break;
        }
      }
      if (!separates) {
        graph->mutable_node(n.id).kind = NodeKind::kFalseDoor;
        ++dropped;
        changed = true;
        break;  // components changed; recompute
      }
    }
  }
  return dropped;
}

}  // namespace seekmap::navgraph
