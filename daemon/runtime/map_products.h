#ifndef SEEKMAP_DAEMON_RUNTIME_MAP_PRODUCTS_H_
#define SEEKMAP_DAEMON_RUNTIME_MAP_PRODUCTS_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/mapping/map_consistency.h"
#include "core/mapping/occupancy_grid.h"
#include "core/navgraph/nav_graph.h"
#include "core/navgraph/room_areas.h"
#include "core/navgraph/room_partition.h"
#include "core/navigation/path_planner.h"
#include "core/sensors/sensor_types.h"

namespace seekmap::runtime {

// What the API serves about the map, derived from the mapping state off the
// real-time loop (on the map-products worker) and published as an
// immutable snapshot: the occupancy grid at the optimised poses, the
// navigation graph with its rooms, each room's area and outline.
//
// Rooms are segmented by navgraph::SegmentRooms with map cues (the
// evaluation's combined method): graph rooms keep the mapping thread's
// partition ids (doors the cues refute merge rooms, keeping the oldest id);
// extra rooms (cut off by cues, or free space no node reaches) have areas
// and outlines but no nodes, and keep their ids from one build to the next
// by overlap with the previous build's (ids from navgraph::kFirstExtraRoomId
// on, never reused within a map).
struct MapProducts {
  // Increases with every publication.
  uint64_t version = 0;
  // Which mapping state (map) the products were built from: builds of the
  // same generation continue each other's extra-room ids.
  uint64_t generation = 0;
  // Laser scans integrated when the inputs were taken.
  uint64_t laser_scans = 0;
  // Empty (width 0) without SLAM or before the first scan.
  mapping::OccupancyGrid grid;
  // Where the robot fits on `grid` (the navigator plans on it); null
  // without a grid or when MapProductsInputs::clearance_m is 0.
  std::shared_ptr<const navigation::GridClearance> clearance;
  // The mapping thread's graph; with a grid, the doors the map cues refuted
  // are kFalseDoor here.
  navgraph::NavGraph graph;
  // Graph rooms of `graph`.
  navgraph::RoomPartition rooms;
  // Areas of the graph rooms and of the extra rooms (areas.extra_rooms).
  navgraph::RoomAreas areas;
  // (mapping-thread room id, room here) for the ids that differ (rooms
  // merged by refuted doors), ascending.
  std::vector<std::pair<navgraph::RoomId, navgraph::RoomId>> merged_rooms;
  // The robot's room when the inputs were taken (RoomOf; invalid when none).
  navgraph::RoomId robot_room;
  int dropped_doors = 0;
  // Laser doors refuted by the map cues.
  int map_refuted_doors = 0;
  sensors::Pose2 robot_pose;
  // The SLAM map's consistency (mapping::EvaluateConsistency) over its
  // first `consistency_nodes` nodes; unset without SLAM or before the map
  // has any node.
  std::optional<mapping::MapConsistency> consistency;
  size_t consistency_nodes = 0;

  bool IsExtraRoom(navgraph::RoomId room) const;
  // A graph room or an extra room.
  bool HasRoom(navgraph::RoomId room) const;
  // Graph rooms then extra rooms, ascending within each.
  std::vector<navgraph::RoomId> RoomIds() const;
  // The room of a robot (or place) at (x_m, y_m) whose graph node is `node`
  // and whose room in the mapping thread's partition is `graph_room`: the
  // extra room at that point if there is one (a room the cues split, or
  // space no node reaches), else the node's room here (for nodes newer than
  // `graph`: graph_room, through merged_rooms).
  navgraph::RoomId RoomOf(navgraph::NodeId node, navgraph::RoomId graph_room, double x_m,
                          double y_m) const;
};

// Where the consistency comes from: the builder's view while mapping, the
// loaded map while localising. Empty = none.
using ConsistencySource = std::function<mapping::MapConsistency()>;

// Inputs captured on the mapping thread.
struct MapProductsInputs {
  uint64_t laser_scans = 0;
  uint64_t generation = 0;
  navgraph::NavGraph graph;
  navgraph::RoomPartition rooms;
  navgraph::NodeId robot_node;
  int dropped_doors = 0;
  sensors::Pose2 robot_pose;
  // The previous products of the same generation (null: none): their extra
  // rooms keep their ids.
  std::shared_ptr<const MapProducts> previous;
  // Without `previous`: the extra rooms of the stored map this state was
  // restored from (MappingState::extra_room_areas; null: none). They keep
  // their ids in the same way.
  std::shared_ptr<const navgraph::RoomAreas> stored_areas;
  // Fresh extra-room ids start at least here (the map's stored counter).
  int32_t next_extra_room_id = navgraph::kFirstExtraRoomId;
  // The SLAM map's nodes when the inputs were taken, and how to measure its
  // consistency. The previous products' measure is kept while the map has
  // grown by less than kConsistencyRegrowth of its nodes (and 100 nodes):
  // it costs about 0.5 s for Intel's 6700 nodes.
  size_t slam_nodes = 0;
  ConsistencySource consistency;
  // The robot's radius and margin for MapProducts::clearance; 0 = none.
  double clearance_m = 0.0;
};

inline constexpr double kConsistencyRegrowth = 0.1;

// Cell values of mapping::OccupancyGrid below this percentage are free for
// room areas (map_server's free_thresh 0.196 ~ 20 %).
inline constexpr int kFreeBelowPercent = 20;

// Where the grid comes from: MapBuilder::RenderOccupancyGrid while mapping
// (slow: about 1 s for the whole Intel log), the localizer's fixed grid
// while localising. Empty = no grid.
using GridSource = std::function<mapping::OccupancyGrid()>;

// Takes the grid (no grid: the mapping thread's rooms, no cues, and of the
// areas only the previous or stored extra rooms, e.g. a restored map's until
// its grid is rendered) and segments the rooms (see MapProducts). Run off
// the real-time loops.
MapProducts BuildMapProducts(MapProductsInputs inputs, const GridSource& grid, uint64_t version);

// Room labels are stored at once, a map's state (with its extra-room
// counter) only on SaveMap: when a stored map is restored, fresh extra-room
// ids must also start above every labelled one, so that no label moves to
// another room. Returns max(next_extra_room_id, largest labelled id in the
// extra rooms' range below kMaxLabelledExtraRoomId + 1). The bound keeps a
// stray label (one stored before LabelRoom checked ids) from pushing the
// counter to its end, where the segmentation would run out of ids.
inline constexpr int32_t kMaxLabelledExtraRoomId = 1 << 30;
int32_t ExtraRoomIdAboveLabels(int32_t next_extra_room_id,
                               const std::vector<uint64_t>& labelled_room_ids);

// The same for graph rooms (whose counter is saved with the graph): returns
// max(next_room_id, largest labelled id below kMaxLabelledGraphRoomId + 1).
int32_t GraphRoomIdAboveLabels(int32_t next_room_id,
                               const std::vector<uint64_t>& labelled_room_ids);

// Graph-room ids from here up to the extra rooms' range can be labelled only
// once a room has them: a label there cannot push the graph's counter into
// the extra range (LabelRoom refuses it, GraphRoomIdAboveLabels ignores it).
inline constexpr int32_t kMaxLabelledGraphRoomId = navgraph::kFirstExtraRoomId / 2;

// Whether LabelRoom may name `room_id`: a room of `products`, an id that has
// a label already, or an id no room has yet in the graph rooms' range below
// kMaxLabelledGraphRoomId (a label waiting for its room). Extra-room ids are
// handed out by the segmentation only: one it has not given out yet is no
// room (labelling it would also raise the restored counter to it).
bool MayLabel(const MapProducts& products, uint64_t room_id, bool already_labelled);

// The free space of an occupancy grid for room segmentation (free = known and
// below kFreeBelowPercent).
navgraph::FreeSpaceGrid FreeSpaceOf(const mapping::OccupancyGrid& grid);

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_MAP_PRODUCTS_H_
