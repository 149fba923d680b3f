// Paths over the navigation graph and the free-space test they are checked
// with. Frame: the map frame, metres.
#ifndef SEEKMAP_CORE_NAVIGATION_PATH_PLANNER_H_
#define SEEKMAP_CORE_NAVIGATION_PATH_PLANNER_H_

#include <functional>
#include <vector>

#include "absl/status/statusor.h"
#include "core/mapping/occupancy_grid.h"
#include "core/navgraph/nav_graph.h"

namespace seekmap::navigation {

// Where a round robot of radius_m fits on an occupancy grid: cells at or
// above occupied_percent are obstacles the robot keeps radius_m from;
// unknown cells (and everything outside the grid) are not free either (a
// path stays on mapped free space) except within radius_m of a segment's
// ends (the robot's own footprint, which its laser may not see).
//
// Thread-compatible; immutable after construction.
class GridClearance {
 public:
  GridClearance(const mapping::OccupancyGrid& grid, double radius_m, int occupied_percent = 50);

  // Distance from (x_m, y_m) to the nearest obstacle cell, metres (0 in an
  // obstacle; outside the grid: radius_m, the edge of free).
  double ClearanceAt(double x_m, double y_m) const;
  bool Known(double x_m, double y_m) const;
  // Known, and radius_m from every obstacle.
  bool Free(double x_m, double y_m) const {
    return ClearanceAt(x_m, y_m) >= radius_m_ && Known(x_m, y_m);
  }
  // Every point of the segment (sampled at half a cell) radius_m from every
  // obstacle and known, but within radius_m of its ends: there unknown
  // cells pass (see the class comment), and a start (x0, y0) closer than
  // radius_m to an obstacle only asks that the clearance not fall below its
  // own (the robot may leave a tight spot, not go deeper into it).
  bool SegmentFree(double x0_m, double y0_m, double x1_m, double y1_m) const;
  double radius_m() const { return radius_m_; }

 private:
  double radius_m_;
  double outside_clearance_m_;
  double resolution_m_ = 0.05;
  double origin_x_ = 0.0, origin_y_ = 0.0;
  int width_ = 0, height_ = 0;
  std::vector<float> clearance_m_;
  std::vector<uint8_t> known_;
};

// Whether the robot can drive straight from (x0, y0) to (x1, y1) (the
// planner passes the robot's start as (x0, y0)).
using SegmentFreeFn = std::function<bool(double x0, double y0, double x1, double y1)>;

struct Waypoint {
  double x_m = 0.0;
  double y_m = 0.0;
  // The graph node this waypoint is (invalid for the start and the goal).
  navgraph::NodeId node;
};

struct Path {
  // From the start to the goal; the first is the start, the last the goal.
  std::vector<Waypoint> waypoints;
  double length_m = 0.0;
};

struct PlannerOptions {
  // How many of the nodes nearest to the start (and to the goal) are tried
  // as the entry (and exit) of the graph, nearest first.
  int entry_candidates = 8;
  // Drop waypoints the robot can drive past in a straight line.
  bool shortcut = true;
};

// A* over the graph on edge lengths (Euclidean between nodes; every node is
// passable), straight to the goal when nothing is in the way, else entering at the nearest node in
// straight free reach of the start and leaving at the nearest in reach of the goal. Errors:
// NotFound naming the position when no node is in reach of the start or of
// the goal, or when the graph does not connect them (naming both nodes).
absl::StatusOr<Path> PlanPath(const navgraph::NavGraph& graph, double start_x_m, double start_y_m,
                              double goal_x_m, double goal_y_m, const SegmentFreeFn& segment_free,
                              const PlannerOptions& options = {});

}  // namespace seekmap::navigation

#endif  // SEEKMAP_CORE_NAVIGATION_PATH_PLANNER_H_
