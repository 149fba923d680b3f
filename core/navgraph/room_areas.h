// Room areas on an occupancy grid: every free cell gets the room of the
// graph node nearest to it by geodesic (4-connected BFS) distance over the
// free grid, with each door cut: the free cells on the line through the
// door centre along its jambs, up to the first occupied cell either way. Free
// cells no seed reaches without crossing a cut (the cut cells themselves,
// corners behind refuted geometry) then take the room of the nearest labelled
// cell crossing cuts. Free components no node reaches at all (never
// visited) become extra rooms of their own when they have at least
// min_extra_room_cells cells (else they stay 0).
//
// Optional map cues (RoomAreaOptions::map_door_cuts, e.g. from
// FindGridDoorways): extra cuts. A free component (after all cuts) that no
// graph node reaches, or that holds a room's nodes but is not that room's
// largest component, becomes an extra room (if >= min_cue_room_m2; smaller
// pieces stay with their room) with an id from partition.next_room_id on
// (extra_rooms; not stable across calls: SegmentRooms keeps them stable).
// With closed_pieces_only (default) a room's piece in a component that
// holds another room's largest piece is no room of its own: the cuts
// separate it from its room but not from that other one (a cut between
// furniture inside a room whose wall to the corridor is broken), and it
// keeps its room's label.
//
// Polygons: the outer contours (cv::findContours) of each room's cells,
// simplified with cv::approxPolyDP, in map metres.
#ifndef SEEKMAP_CORE_NAVGRAPH_ROOM_AREAS_H_
#define SEEKMAP_CORE_NAVGRAPH_ROOM_AREAS_H_

#include <cstdint>
#include <vector>

#include "Eigen/Core"
#include "core/navgraph/ids.h"
#include "core/navgraph/nav_graph.h"
#include "core/navgraph/room_partition.h"

namespace seekmap::navgraph {

// The free space of a map, one flag per cell, as room segmentation sees it
// (derived from an occupancy grid, mapping::OccupancyGrid, or a floor plan).
// Cell (cx, cy) covers [origin + cx * res, origin + (cx + 1) * res) in x,
// likewise in y; row-major with row 0 at the LOWEST y (the sim World's
// convention). free[i] != 0 = free.
struct FreeSpaceGrid {
  int width = 0;
  int height = 0;
  double resolution_m = 0.05;
  double origin_x_m = 0.0;
  double origin_y_m = 0.0;
  std::vector<uint8_t> free;

  bool InBounds(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width && cy < height; }
  bool IsFree(int cx, int cy) const { return InBounds(cx, cy) && free[cy * width + cx] != 0; }
  int CellX(double x_m) const;
  int CellY(double y_m) const;
  // The centre of cell (cx, cy), map metres.
  Eigen::Vector2d CellCentre(int cx, int cy) const {
    return {origin_x_m + (cx + 0.5) * resolution_m, origin_y_m + (cy + 0.5) * resolution_m};
  }
};

// A cut across an opening found in the map, map frame.
struct DoorCut {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
};

struct RoomAreaOptions {
  // A door cut reaches at most this far from the door centre, metres.
  // Default 1.0.
  double max_cut_half_length_m = 1.0;
  // approxPolyDP tolerance, metres. Default 0.1.
  double polygon_tolerance_m = 0.1;
  // Free components no node reaches become rooms from this size on, cells
  // (smaller ones stay 0). Default 100 (0.25 m^2 at 5 cm; the IPA metric
  // ignores rooms of <= 100 px).
  int64_t min_extra_room_cells = 100;
  // ... and only if some cell of it is at least this far from every
  // obstacle or unknown cell, metres: space a robot fits in, not the thin
  // fans of free cells that laser beams leave through windows and glass
  // doors of a real map. Default 0.2 (0: any shape).
  double min_extra_room_clearance_m = 0.125;
  // A component cut off by map cues becomes a room only from this area on,
  // square metres (smaller pieces, e.g. between furniture and a wall, stay
  // with their room). Default 3.0.
  double min_cue_room_m2 = 3.0;
  // A room's piece becomes an extra room only where the cuts close it off:
  // not in a component holding another room's largest piece (see above).
  // Default true (docs/navgraph.md, 2026-12-20); false: any piece.
  bool closed_pieces_only = true;
  std::vector<DoorCut> map_door_cuts;
  // Wall cuts (e.g. FindWallGaps): after the areas are assigned, a room
  // whose cells fall apart at these cuts into several pieces of at least
  // min_wall_room_m2 keeps its largest piece; each other such piece becomes
  // an extra room. Default 8 square metres.
  std::vector<DoorCut> wall_cuts;
  double min_wall_room_m2 = 8.0;
};

struct RoomPolygon {
  RoomId room;
  std::vector<Eigen::Vector2d> vertices_m;
};

// First id of the extra rooms' own range when their ids are kept stable
// (SegmentRooms with previous areas): far above the graph partition's ids,
// which count up from 1.
inline constexpr int32_t kFirstExtraRoomId = 1 << 24;

struct RoomAreas {
  int width = 0;
  int height = 0;
  // Room id per cell (grid layout), 0 = none.
  std::vector<int32_t> labels;
  std::vector<RoomPolygon> polygons;
  // Rooms created by map cues and free components no node reaches (see
  // above).
  std::vector<RoomId> extra_rooms;
  // The next fresh id of a stable extra room (SegmentRooms with previous
  // areas); never decreases from one segmentation to the next. AssignRoomAreas
  // leaves it alone.
  int32_t next_extra_room_id = kFirstExtraRoomId;
  double resolution_m = 0.05;
  double origin_x_m = 0.0;
  double origin_y_m = 0.0;

  // The room at a map point; invalid outside the grid or on unassigned cells.
  RoomId RoomAt(double x_m, double y_m) const;
  // The room of something seen at (x_m, y_m) from (from_x_m, from_y_m): of
  // the first assigned cell on the segment from the point towards the
  // viewer (an object on furniture or against a wall stands on cells no
  // room has; the viewer saw it across its room). Invalid when no cell of
  // the segment is assigned.
  RoomId RoomSeenFrom(double x_m, double y_m, double from_x_m, double from_y_m) const;
  int64_t AreaCells(RoomId room) const;
};

// The cut mask used by AssignRoomAreas (1 = cut cell, grid layout): the
// graph's door lines and options.map_door_cuts.
std::vector<uint8_t> DoorCutMask(const FreeSpaceGrid& grid, const NavGraph& graph,
                                 const RoomAreaOptions& options);

// Map analogue of the seed's loop rule: a door of the graph whose two sides
// (0.3 m either side of its centre, across the jamb line) are connected in
// the free grid with all cuts in place does not separate anything (one can
// walk around it: a gap between furniture); it becomes a kFalseDoor.
// Returns how many.
int RefuteDoorsNotSeparating(const FreeSpaceGrid& grid, const RoomAreaOptions& options,
                             NavGraph* graph);

RoomAreas AssignRoomAreas(const FreeSpaceGrid& grid, const NavGraph& graph,
                          const RoomPartition& partition,
                          const RoomAreaOptions& options = RoomAreaOptions());

// Replaces areas->polygons with the outlines of every room in
// areas->labels (cv::findContours + cv::approxPolyDP with tolerance_m).
void ComputeRoomPolygons(const FreeSpaceGrid& grid, double tolerance_m, RoomAreas* areas);

// Rooms that touch in the open are one room. Two rooms touch in the open
// along the cell edges between a cell of one and a cell of the other where
// neither cell is cut (`cut`: one per cell, e.g. DoorCutMask with all the
// map cues' cuts) and, with `region` (one per cell, -1 = none), both cells
// lie in the same region (e.g. a room of the walls' layout). Rooms whose
// open edges add up to at least min_open_m (edges times the resolution)
// merge, transitively and until nothing more does, into the one with the
// smallest id: the oldest graph room, else the oldest extra room. The
// partition follows: the merged rooms' nodes and doors go to that room,
// and a door whose rooms all merged becomes a kFalseDoor of `graph` and a
// node of the room. The areas' labels, extra-room list and polygons
// (polygon_tolerance_m) follow too. The merged room need not be connected
// in the graph. Returns the number of rooms merged away.
int MergeRoomsTouchingInTheOpen(const FreeSpaceGrid& grid, const std::vector<uint8_t>& cut,
                                const std::vector<int32_t>* region, double min_open_m,
                                double polygon_tolerance_m, NavGraph* graph,
                                RoomPartition* partition, RoomAreas* areas);

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_ROOM_AREAS_H_
