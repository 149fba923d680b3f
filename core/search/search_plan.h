// Where the robot looks for objects: the stops of a search over the
// navigation graph and the views taken at each stop. Pure. Frame: the map
// frame, metres, radians.
#ifndef SEEKMAP_CORE_SEARCH_SEARCH_PLAN_H_
#define SEEKMAP_CORE_SEARCH_SEARCH_PLAN_H_

#include <vector>

#include "absl/status/status.h"
#include "core/navgraph/nav_graph.h"
#include "core/navgraph/room_partition.h"

namespace seekmap::search {

struct SearchStop {
  navgraph::NodeId node;
  double x_m = 0.0, y_m = 0.0;
  navgraph::RoomId room;
};

// The stops of a search of `rooms` (every room when empty): the nodes of
// those rooms that are neither doors nor next to a door (the seed: a robot
// in a doorway sees little of either room), ordered by a greedy
// nearest-neighbour tour from (x_m, y_m) (straight-line distances). A room
// all of whose nodes are next to doors keeps its node farthest from them so
// that every room asked for gets a stop.
std::vector<SearchStop> PlanStops(const navgraph::NavGraph& graph,
                                  const navgraph::RoomPartition& partition,
                                  const std::vector<navgraph::RoomId>& rooms, double x_m,
                                  double y_m);

// One view: the robot's heading (map frame) and the pan-tilt unit's pan and
// tilt relative to the robot.
struct ViewDirection {
  double heading_rad = 0.0;
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
};

struct ScheduleOptions {
  // Robot headings per stop, evenly spread (the seed: 2).
  int headings = 2;
  // Pan angles per heading, evenly spread over +-pan_span_rad / 2 (the
  // seed: 4 over 180 degrees, with the VC-C4's 47.5 degree view at 1x).
  int pans = 4;
  double pan_span_rad = 2.356;  // 135 degrees between the outer pans' centres
  // Tilt of every view (looking down a little onto tables and counters).
  double tilt_rad = -0.2;

  absl::Status Validate() const;  // InvalidArgument naming the field
};

// The seed's fixed schedule at a stop where the robot arrived with heading
// `heading_rad`: for each heading (heading_rad, + 2 pi / headings, ...),
// each pan from right to left.
std::vector<ViewDirection> SeedSchedule(double heading_rad, const ScheduleOptions& options);

}  // namespace seekmap::search

#endif  // SEEKMAP_CORE_SEARCH_SEARCH_PLAN_H_
