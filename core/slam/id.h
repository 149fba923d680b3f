#ifndef SEEKMAP_CORE_SLAM_ID_H_
#define SEEKMAP_CORE_SLAM_ID_H_

#include "core/common/ids.h"

namespace seekmap::slam {

// Small value ids for what local SLAM produces; the global layer refers to
// nodes and submaps by these (never by pointers). Values are dense indices
// 0, 1, 2, ... in creation order within one LocalSlam.
struct NodeIdTag {};
struct SubmapIdTag {};
using NodeId = StrongId<NodeIdTag>;
using SubmapId = StrongId<SubmapIdTag>;

}  // namespace seekmap::slam

#endif  // SEEKMAP_CORE_SLAM_ID_H_
