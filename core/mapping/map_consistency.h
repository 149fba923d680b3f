#ifndef SEEKMAP_CORE_MAPPING_MAP_CONSISTENCY_H_
#define SEEKMAP_CORE_MAPPING_MAP_CONSISTENCY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/mapping/frozen_map.h"

namespace seekmap::mapping {

// Options of the ground-truth-free consistency measure (see
// EvaluateConsistency).
struct MapConsistencyOptions {
  // Cell size of the hit / pass-through count grids.
  double resolution_m = 0.1;
  // Nodes are grouped into blocks of this much log time; a block is tested
  // against the map of all other nodes except those of the
  // `excluded_neighbour_blocks` blocks on either side, so that what is
  // tested is the agreement of walls seen at least this long apart.
  double block_duration_s = 30.0;
  int excluded_neighbour_blocks = 1;
  // An endpoint agrees when a cell within this many cells (Chebyshev) is
  // occupied in the rest of the map; it contradicts when every such cell is
  // confidently free there.
  int tolerance_cells = 1;
  // A cell is confidently free when at least this many nodes' rays passed
  // through it and none ended in it (per node, a cell counts once).
  int min_free_observations = 3;
  // Only static structure is tested: an endpoint whose cell, within its
  // own window, was hit by at least this many nodes and by no fewer than
  // passed through it. A person walking by is hit a few times and then
  // seen through; without this, busy corridors (ACES) read as broken.
  int min_static_hits = 2;
  // Blocks with fewer tested endpoints than this are not candidates for
  // the worst block.
  int min_tested_per_block = 500;
  // Bound on the bounding box, in tiles of 32 x 32 cells (a pointer each;
  // cells are allocated only where rays go): 2^22 is 6.5 km square at
  // 0.1 m. A larger map is not evaluated (MapConsistency::too_large).
  double max_tiles = 4194304.0;

  bool IsValid(std::string* error) const;
};

struct BlockConsistency {
  double start_s = 0.0;  // log time of the block's first node
  int nodes = 0;
  int64_t agreeing = 0;
  int64_t contradicting = 0;
};

// The share of scan endpoints that land where the rest of the map, seen
// at other times, has free space. A map whose loops closed wrongly (a
// corridor drawn twice at an angle) has walls of one pass inside the free
// space of another; a consistent one has them on each other's walls.
// People and doors add a small floor (about 1-3 % in office logs).
struct MapConsistency {
  // The map's extent exceeded max_tiles; nothing was evaluated.
  bool too_large = false;
  int blocks = 0;
  // Endpoints on cells the rest of the map observed (occupied or free
  // within the tolerance); endpoints elsewhere are not tested.
  int64_t agreeing = 0;
  int64_t contradicting = 0;
  // contradicting / (agreeing + contradicting); 0 when nothing was tested.
  double contradiction_ratio = 0.0;
  // The block with the highest ratio among those with at least
  // min_tested_per_block tested endpoints (-1: none).
  int worst_block = -1;
  double worst_block_ratio = 0.0;
  // Its start, seconds after the first node.
  double worst_block_offset_s = 0.0;
  std::vector<BlockConsistency> per_block;
};

// One node as the measure sees it: map-frame pose and range data (robot
// frame; not owned, must outlive the call).
struct ConsistencyNode {
  double timestamp_s = 0.0;
  Rigid2 pose;
  const slam::RangeData* range_data = nullptr;
};

// Evaluates the map's self-consistency without ground truth: every node's
// returns (map frame) against hit and pass-through counts of the nodes
// outside its time window. Pure; O(total ray length / resolution) three
// times (all nodes once, each node in and out of the sliding window), 12
// bytes per cell that rays cross. Nodes with a non-finite time or pose are
// left out.
// With `contradictions`, also appends the contradicting endpoints (map
// frame), to show where a map is broken.
MapConsistency EvaluateConsistency(const std::vector<ConsistencyNode>& nodes,
                                   const MapConsistencyOptions& options,
                                   std::vector<Eigen::Vector2d>* contradictions = nullptr);
// The same over a stored map's nodes.
MapConsistency EvaluateConsistency(const FrozenMap& map, const MapConsistencyOptions& options,
                                   std::vector<Eigen::Vector2d>* contradictions = nullptr);

}  // namespace seekmap::mapping

#endif  // SEEKMAP_CORE_MAPPING_MAP_CONSISTENCY_H_
