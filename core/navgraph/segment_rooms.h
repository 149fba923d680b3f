// Room segmentation of an occupancy grid: the seed's navigation-graph method
// plus map cues, the "combined" method of docs/navgraph.md, in one call used
// by both the evaluation (`seekmap-eval rooms`) and the daemon's map
// products.
//
// Steps, in this order (each reads the graph as the previous left it):
//   1. map cues on the laser doors: RefuteDoorsByMap (jambs are not walls);
//   2. cut sources, in the walls' frame (WallFrame: the grid turned so that
//      its walls are axis-aligned, when they are not): FindGridDoorways,
//      appended to the area options' map_door_cuts; FindWallGaps (gaps of
//      broken walls), cuts for step 3 only, and with wall_gap_rooms_m2 > 0
//      also RoomAreaOptions::wall_cuts; FindWallLayout (the walls' layout),
//      whose rooms' common edges with layout_rooms_m2 > 0 are wall_cuts too;
//   3. RefuteDoorsNotSeparating with all cuts and the wall gaps in place;
//   4. PartitionRooms(graph, previous): graph rooms, stable ids;
//   5. AssignRoomAreas: areas, and extra rooms (cut off by the cues, or free
//      space no node reaches);
//   6. with map cues and open_merge_m > 0: MergeRoomsTouchingInTheOpen,
//      rooms that touch along open_merge_m of uncut cell edges inside one
//      room of the walls' layout are one room (cuts: the doors', the grid
//      doorways and the wall cuts);
//   7. with previous_areas: stable extra-room ids (below).
// Without map_cues only steps 4, 5 and 7 run (the seed-only method).
//
// Stable extra-room ids (previous_areas given): an extra room has no graph
// nodes, so PartitionRooms cannot keep its id. Each new extra room instead
// takes the id of the previous extra room that covers most of its cells
// (cell centres looked up in previous_areas by map coordinates, so the grid
// may grow or move), if that overlap is more than half of the new room's
// cells; candidates are served largest overlap first, so an old id goes to
// at most one new room, the one overlapping it most. Any other extra room
// gets a fresh id from RoomAreas::next_extra_room_id, which starts at
// kFirstExtraRoomId and only grows (carried over from previous_areas): ids
// are never reused, and they stay apart from the graph partition's ids,
// which count up from 1 and would need 2^24 rooms to reach that range.
// Without previous_areas (one-shot use, e.g. the evaluation) extra rooms
// keep AssignRoomAreas' ids, right after the partition's.
#ifndef SEEKMAP_CORE_NAVGRAPH_SEGMENT_ROOMS_H_
#define SEEKMAP_CORE_NAVGRAPH_SEGMENT_ROOMS_H_

#include <vector>

#include "core/navgraph/grid_doorways.h"
#include "core/navgraph/nav_graph.h"
#include "core/navgraph/room_areas.h"
#include "core/navgraph/room_partition.h"
#include "core/navgraph/wall_gaps.h"
#include "core/navgraph/wall_layout.h"

namespace seekmap::navgraph {

struct RoomSegmentationOptions {
  // Apply the map cues (steps 1-3); false = the seed-only method.
  bool map_cues = true;
  // With map cues: step 3 (RefuteDoorsNotSeparating).
  bool refute_unseparating_doors = true;
  GridDoorwayOptions doorways;
  // With map cues: run the row/column cut sources in the walls' frame when
  // the walls are turned 5 degrees or more against the grid's axes.
  bool wall_frame = true;
  // With map cues: FindWallGaps for step 3; > 0 wall_gap_rooms_m2 also
  // splits rooms at them into pieces of at least that area (0: off).
  // Default 8 square metres (docs/navgraph.md).
  bool wall_gaps = true;
  WallGapOptions wall_gap;
  double wall_gap_rooms_m2 = 8.0;
  // With map cues: FindWallLayout, whose rooms' common edges also split
  // rooms (RoomAreaOptions::wall_cuts) into pieces of at least
  // layout_rooms_m2 (0: off). Default 8 square metres (docs/navgraph.md).
  WallLayoutOptions layout;
  double layout_rooms_m2 = 8.0;
  // With map cues: step 6. Rooms whose cells touch along at least this many
  // metres of cell edges that no cut crosses, within one room of the walls'
  // layout (anywhere when layout_rooms_m2 is 0), are one room: the border
  // two rooms' areas met at in the open is no wall and no door. 0: off.
  // Default 1.5 (docs/navgraph.md).
  double open_merge_m = 1.5;
  // Area options; the cut sources append to a copy of its map_door_cuts.
  RoomAreaOptions areas;
};

struct RoomSegmentation {
  // The input graph with the doors the cues refuted turned into kFalseDoor.
  NavGraph graph;
  RoomPartition partition;
  RoomAreas areas;
  // Laser doors refuted by steps 1 and 3.
  int map_refuted_doors = 0;
  // Cuts found by FindGridDoorways.
  int map_doorways = 0;
  // Cuts found by FindWallGaps (map frame) and the walls' direction
  // (DominantWallAngle; radians).
  std::vector<DoorCut> wall_gaps;
  double wall_angle_rad = 0.0;
  // Cuts from FindWallLayout (map frame).
  std::vector<DoorCut> layout_cuts;
  // Rooms merged away by step 6.
  int open_merges = 0;
  // All cuts used for the areas (options.areas.map_door_cuts + sources).
  std::vector<DoorCut> map_door_cuts;
};

// Pure; see the file comment. `previous` is the partition whose ids the
// graph rooms keep (an empty RoomPartition for none).
RoomSegmentation SegmentRooms(const FreeSpaceGrid& grid, NavGraph graph,
                              const RoomPartition& previous, const RoomSegmentationOptions& options,
                              const RoomAreas* previous_areas = nullptr);

// Step 7 on its own: renumbers areas->extra_rooms (cells, polygons, list)
// by overlap with previous's extra rooms, fresh ids from
// max(previous.next_extra_room_id, kFirstExtraRoomId) on; sets
// areas->next_extra_room_id.
void KeepExtraRoomIds(const RoomAreas& previous, RoomAreas* areas);

// What KeepExtraRoomIds reads of `areas`: the extra rooms' cells (all other
// labels 0), their polygons, the list and the counter. What a stored map
// keeps of its areas (the graph restores its own rooms).
RoomAreas ExtraRoomsOnly(const RoomAreas& areas);

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_SEGMENT_ROOMS_H_
