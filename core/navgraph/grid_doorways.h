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

#include "core/navgraph/room_areas.h"

namespace seekmap::navgraph {

struct GridDoorwayOptions {
  // Defaults 0.5, 1.3, 0.5, 0.3 metres.
  double min_width_m = 0.5;
  double max_width_m = 1.3;
  double max_depth_m = 0.5;
  double widen_m = 0.3;
};

std::vector<DoorCut> FindGridDoorways(const OccupancyGrid& grid,
                                      const GridDoorwayOptions& options = GridDoorwayOptions());

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_GRID_DOORWAYS_H_
