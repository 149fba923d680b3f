// Map cue for rooms: door-width openings of an occupancy grid, found as
// short axis-aligned narrowings. For a row (column) of the grid, a free run
// bounded by occupied cells on both ends whose length is in
// [min_width_m, max_width_m] is a doorway when, walking from its middle
// perpendicular to it, the free space widens by at least widen_m within
// max_depth_m on BOTH sides (a hole in a wall, not a corridor) and the run is
// the narrowest of that stretch. Overlapping hits of one opening are reduced
// to the middle one. Only axis-aligned openings are found (most floor plans
// are drawn that way); the cut is the run itself.
#ifndef SEEKMAP_CORE_NAVGRAPH_GRID_DOORWAYS_H_
#define SEEKMAP_CORE_NAVGRAPH_GRID_DOORWAYS_H_

#include <vector>

#include "core/navgraph/nav_graph.h"
#include "core/navgraph/room_areas.h"

namespace seekmap::navgraph {

struct GridDoorwayOptions {
  // Defaults 0.5, 1.8, 0.5, 0.3 metres (1.8: floor plans' ground truth also
  // closes wide openings between a room and a corridor; measured on five IPA
  // maps against 1.3, see the commit message).
  double min_width_m = 0.5;
  double max_width_m = 1.8;
  double max_depth_m = 0.5;
  double widen_m = 0.3;
  // A doorway is a hole in a WALL: from each end of the cut, obstacles
  // continue for at least this long along the cut's line or at a right
  // angle to it (a door beside a room's corner), within two cells, metres. Tells doors from gaps
  // between pieces of furniture. Default 0.3; 0 disables the test.
  double min_wall_m = 0.3;
  // And at least one end's wall runs on for this long in line with the
  // opening (a door lies in a wall; a gap between two pieces of furniture,
  // or between furniture and a wall corner, mostly does not), metres.
  // Default 0.6 (0.45 / 0.6 / 0.8 measured on all IPA and ROSE2 maps:
  // docs/navgraph.md); 0 disables it.
  double min_long_wall_m = 0.6;
};

std::vector<DoorCut> FindGridDoorways(const FreeSpaceGrid& grid,
                                      const GridDoorwayOptions& options = GridDoorwayOptions());

// Whether obstacles continue for min_wall_m beyond both a and b, along the
// line a-b or at a right angle to it (after at most 0.2 m of free space next to each end: laser
// jamb points lie on the obstacle's surface), and for min_long_wall_m along the line beyond at
// least one of them (0: not required).
bool WallsContinue(const FreeSpaceGrid& grid, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                   double min_wall_m, double min_long_wall_m = 0.0);

// Map cue on the graph's doors: a door whose jambs are not walls
// (WallsContinue with min_wall_m, min_long_wall_m fails) becomes a
// kFalseDoor. Returns how many.
int RefuteDoorsByMap(const FreeSpaceGrid& grid, double min_wall_m, double min_long_wall_m,
                     NavGraph* graph);

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_GRID_DOORWAYS_H_
