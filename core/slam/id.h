#ifndef SEEKMAP_CORE_SLAM_ID_H_
#define SEEKMAP_CORE_SLAM_ID_H_

#include <compare>

namespace seekmap::slam {

// Small value ids for what local SLAM produces; the global layer refers to
// nodes and submaps by these (never by pointers). Values are dense indices
// 0, 1, 2, ... in creation order within one LocalSlam.
struct NodeId {
  int value = -1;
  auto operator<=>(const NodeId&) const = default;
};

struct SubmapId {
  int value = -1;
  auto operator<=>(const SubmapId&) const = default;
};

}  // namespace seekmap::slam

#endif  // SEEKMAP_CORE_SLAM_ID_H_
