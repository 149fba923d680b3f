#ifndef SEEKMAP_CORE_MAPPING_FROZEN_MAP_H_
#define SEEKMAP_CORE_MAPPING_FROZEN_MAP_H_

#include <vector>

#include "core/common/rigid2.h"
#include "core/slam/line_extractor.h"
#include "core/slam/range_data.h"

namespace seekmap::mapping {

// One node of a finished map: the robot pose in the map frame, as the last
// optimisation left it, and what the laser saw there.
struct FrozenMapNode {
  double timestamp_s = 0.0;
  Rigid2 pose;
  // Robot (tracking) frame, voxel filtered as local SLAM inserted it.
  slam::RangeData range_data;
};

// A map as stored maps keep it and localisation uses it: every node of the
// SLAM map at its optimised pose. The submaps' grids are not kept: they are
// re-rendered from the nodes (the same insertion as mapping), which is
// smaller to store than the grids and independent of how mapping cut the
// trajectory into submaps.
struct FrozenMap {
  std::vector<FrozenMapNode> nodes;
  // Line features (split-and-merge per scan), map frame.
  std::vector<slam::LineSegment> lines;
};

}  // namespace seekmap::mapping

#endif  // SEEKMAP_CORE_MAPPING_FROZEN_MAP_H_
