// Map cue for rooms on real (SLAM) maps, whose walls are often broken into
// fragments with gaps the free space leaks through: wall lines are long
// axis-aligned bands of the grid that are mostly occupied; the free cells in
// the gaps of such a line are cuts, which closes the wall for the room
// areas (and for the separation test of laser doors). For a row (column) v,
// the band is rows v - band_cells .. v + band_cells; a band cell is
// occupied when any of its rows is. A line is a stretch of the band from an
// occupied cell to an occupied cell with no free stretch longer than
// max_gap_m, at least min_length_m long and at least min_fill occupied.
// Only axis-aligned walls are found.
#ifndef SEEKMAP_CORE_NAVGRAPH_WALL_GAPS_H_
#define SEEKMAP_CORE_NAVGRAPH_WALL_GAPS_H_

#include <vector>

#include "core/navgraph/room_areas.h"

namespace seekmap::navgraph {

struct WallGapOptions {
  // Defaults 3.0 m, 0.3, 2.0 m, 1 cell, 3 cells (chosen on the two ROSE2 dev
  // maps and the IPA maps, docs/navgraph.md).
  double min_length_m = 3.0;
  double min_fill = 0.3;
  double max_gap_m = 2.0;
  int band_cells = 1;
  // A wall cell has free space within this many cells on both sides of the
  // band (walls between free areas, not the map's outer boundary).
  int side_cells = 3;
};

// The cuts: one per free run of each band row inside a wall line.
std::vector<DoorCut> FindWallGaps(const FreeSpaceGrid& grid,
                                  const WallGapOptions& options = WallGapOptions());

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_WALL_GAPS_H_
