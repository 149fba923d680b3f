#include "daemon/runtime/map_products.h"

#include <algorithm>
#include <cstdint>
#include <utility>

#include "core/mapping/map_builder.h"
#include "core/navgraph/segment_rooms.h"

namespace seekmap::runtime {

navgraph::FreeSpaceGrid FreeSpaceOf(const mapping::OccupancyGrid& grid) {
  navgraph::FreeSpaceGrid out;
  out.width = grid.width;
  out.height = grid.height;
  out.resolution_m = grid.resolution_m;
  out.origin_x_m = grid.origin.x();
  out.origin_y_m = grid.origin.y();
  out.free.resize(grid.cells.size());
  for (size_t i = 0; i < grid.cells.size(); ++i) {
    const int8_t v = grid.cells[i];
    out.free[i] = (v != mapping::OccupancyGrid::kUnknown && v < kFreeBelowPercent) ? 1 : 0;
  }
  return out;
}

int32_t ExtraRoomIdAboveLabels(int32_t next_extra_room_id,
                               const std::vector<uint64_t>& labelled_room_ids) {
  int32_t next = std::max(next_extra_room_id, navgraph::kFirstExtraRoomId);
  for (uint64_t id : labelled_room_ids) {
    if (id >= static_cast<uint64_t>(navgraph::kFirstExtraRoomId) &&
        id < static_cast<uint64_t>(kMaxLabelledExtraRoomId)) {
      next = std::max(next, static_cast<int32_t>(id + 1));
    }
  }
  return next;
}

int32_t GraphRoomIdAboveLabels(int32_t next_room_id,
                               const std::vector<uint64_t>& labelled_room_ids) {
  int32_t next = std::max(next_room_id, 1);
  for (uint64_t id : labelled_room_ids) {
    if (id >= 1 && id < static_cast<uint64_t>(kMaxLabelledGraphRoomId)) {
      next = std::max(next, static_cast<int32_t>(id + 1));
    }
  }
  return next;
}

bool MayLabel(const MapProducts& products, uint64_t room_id, bool already_labelled) {
  if (room_id == 0 || room_id > static_cast<uint64_t>(INT32_MAX)) return false;
  if (already_labelled || products.HasRoom(navgraph::RoomId(static_cast<int32_t>(room_id)))) {
    return true;
  }
  if (room_id < static_cast<uint64_t>(kMaxLabelledGraphRoomId)) return true;
  if (room_id < static_cast<uint64_t>(navgraph::kFirstExtraRoomId)) {
    return room_id < static_cast<uint64_t>(products.rooms.next_room_id);
  }
  return room_id < static_cast<uint64_t>(products.areas.next_extra_room_id);
}

bool MapProducts::IsExtraRoom(navgraph::RoomId room) const {
  return std::find(areas.extra_rooms.begin(), areas.extra_rooms.end(), room) !=
         areas.extra_rooms.end();
}

bool MapProducts::HasRoom(navgraph::RoomId room) const {
  return rooms.FindRoom(room) != nullptr || IsExtraRoom(room);
}

std::vector<navgraph::RoomId> MapProducts::RoomIds() const {
  std::vector<navgraph::RoomId> ids;
  for (const navgraph::Room& r : rooms.rooms) ids.push_back(r.id);
  std::vector<navgraph::RoomId> extra = areas.extra_rooms;
  std::sort(extra.begin(), extra.end());
  ids.insert(ids.end(), extra.begin(), extra.end());
  return ids;
}

navgraph::RoomId MapProducts::RoomOf(navgraph::NodeId node, navgraph::RoomId graph_room, double x_m,
                                     double y_m) const {
  const navgraph::RoomId here = areas.RoomAt(x_m, y_m);
  if (here.valid() && IsExtraRoom(here)) return here;
  if (node.valid() && static_cast<size_t>(node.value) < graph.nodes().size()) {
    return rooms.RoomOfNode(node);
  }
  const auto it = std::lower_bound(merged_rooms.begin(), merged_rooms.end(), graph_room,
                                   [](const std::pair<navgraph::RoomId, navgraph::RoomId>& e,
                                      navgraph::RoomId r) { return e.first < r; });
  return it != merged_rooms.end() && it->first == graph_room ? it->second : graph_room;
}

MapProducts BuildMapProducts(MapProductsInputs inputs, const GridSource& grid, uint64_t version) {
  MapProducts out;
  out.version = version;
  out.generation = inputs.generation;
  out.laser_scans = inputs.laser_scans;
  out.robot_pose = inputs.robot_pose;
  out.dropped_doors = inputs.dropped_doors;
  // Extra-room ids continue the previous build's (same map) and never go
  // below the map's stored counter.
  const navgraph::RoomAreas none;
  const navgraph::RoomAreas* previous_areas = inputs.previous != nullptr ? &inputs.previous->areas
                                              : inputs.stored_areas != nullptr
                                                  ? inputs.stored_areas.get()
                                                  : &none;
  navgraph::RoomAreas floored;
  if (previous_areas->next_extra_room_id < inputs.next_extra_room_id) {
    floored = *previous_areas;
    floored.next_extra_room_id = inputs.next_extra_room_id;
    previous_areas = &floored;
  }
  if (grid) out.grid = grid();
  if (out.grid.width > 0 && out.grid.height > 0 && inputs.clearance_m > 0.0) {
    out.clearance = std::make_shared<const navigation::GridClearance>(out.grid, inputs.clearance_m);
  }
  if (out.grid.width > 0 && out.grid.height > 0) {
    // The evaluation's combined method (graph + map cues, default options):
    // graph rooms keep the mapping thread's ids (inputs.rooms is the
    // partition of the same graph), extra rooms the previous build's.
    navgraph::RoomSegmentation segmentation =
        navgraph::SegmentRooms(FreeSpaceOf(out.grid), std::move(inputs.graph), inputs.rooms,
                               navgraph::RoomSegmentationOptions(), previous_areas);
    for (const navgraph::Room& r : inputs.rooms.rooms) {
      if (r.nodes.empty()) continue;
      const navgraph::RoomId merged = segmentation.partition.RoomOfNode(r.nodes.front());
      if (merged.valid() && merged != r.id) out.merged_rooms.emplace_back(r.id, merged);
    }
    out.graph = std::move(segmentation.graph);
    out.rooms = std::move(segmentation.partition);
    out.areas = std::move(segmentation.areas);
    out.map_refuted_doors = segmentation.map_refuted_doors;
  } else {
    out.graph = std::move(inputs.graph);
    out.rooms = std::move(inputs.rooms);
    out.areas = navgraph::ExtraRoomsOnly(*previous_areas);
  }
  out.robot_room = out.RoomOf(inputs.robot_node, out.rooms.RoomOfNode(inputs.robot_node),
                              inputs.robot_pose.x, inputs.robot_pose.y);
  const MapProducts* previous = inputs.previous.get();
  const bool fresh_enough =
      previous != nullptr && previous->consistency.has_value() &&
      inputs.slam_nodes >= previous->consistency_nodes &&
      inputs.slam_nodes - previous->consistency_nodes <
          std::max<double>(100.0, kConsistencyRegrowth * previous->consistency_nodes);
  if (fresh_enough) {
    out.consistency = previous->consistency;
    out.consistency_nodes = previous->consistency_nodes;
  } else if (inputs.consistency && inputs.slam_nodes > 0) {
    out.consistency = inputs.consistency();
    out.consistency->per_block.clear();  // not served; keeps the snapshot small
    out.consistency_nodes = inputs.slam_nodes;
  }
  return out;
}

}  // namespace seekmap::runtime
