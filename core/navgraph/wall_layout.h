// Map cue for rooms on cluttered real maps (after ROSE2, Luperto et al.): a
// layout of the walls themselves. Long axis-aligned wall faces (obstacle
// cells with free space right above or below them, or left or right) are
// wall lines; lines less than merge_m apart are one wall, at their
// length-weighted mean position, covering the union of their extents. Every
// wall is extended across the whole grid: the walls cut the grid into
// rectangular cells. A cell with at least min_free_share free cells is
// inside; two neighbouring inside cells belong to one layout room unless at
// least min_cover of their common edge is covered by a wall's extents (a
// door gap that the wall line bridges still separates, furniture inside a
// room mostly forms no long line). The cue is the layout rooms' common
// edges as cuts: where rooms of the navigation graph straddle two layout
// rooms, SegmentRooms splits them there (RoomAreaOptions::wall_cuts).
// Only axis-aligned walls are found (SegmentRooms runs it in the walls'
// frame).
#ifndef SEEKMAP_CORE_NAVGRAPH_WALL_LAYOUT_H_
#define SEEKMAP_CORE_NAVGRAPH_WALL_LAYOUT_H_

#include <cstdint>
#include <vector>

#include "core/navgraph/room_areas.h"

namespace seekmap::navgraph {

struct WallLayoutOptions {
  // Defaults chosen on the two ROSE2 dev maps and checked on the 40 IPA
  // maps (docs/navgraph.md).
  double min_length_m = 5.0;  // shortest wall line
  double max_gap_m = 1.0;     // longest break inside a line
  double min_fill = 0.5;      // share of a line's length that is wall face
  double merge_m = 0.5;       // lines closer than this are one wall
  double min_cover = 0.8;     // a cell edge this much covered by a wall separates
  double min_free_share = 0.15;
};

struct WallLayout {
  // Cell boundaries: columns xs[i] .. xs[i + 1] - 1, rows ys[j] .. ys[j + 1] - 1
  // (xs from 0 to width, ys from 0 to height).
  std::vector<int> xs, ys;
  // Layout room per cell (j * (xs.size() - 1) + i), -1 = not inside.
  std::vector<int32_t> room;
  // The common edges of neighbouring inside cells of different rooms, along
  // the wall's row or column, grid frame.
  std::vector<DoorCut> cuts;
};

WallLayout FindWallLayout(const FreeSpaceGrid& grid,
                          const WallLayoutOptions& options = WallLayoutOptions());

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_WALL_LAYOUT_H_
