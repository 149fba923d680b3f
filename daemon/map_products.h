#ifndef SEEKMAP_DAEMON_MAP_PRODUCTS_H_
#define SEEKMAP_DAEMON_MAP_PRODUCTS_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "core/mapping/occupancy_grid.h"
#include "core/navgraph/nav_graph.h"
#include "core/navgraph/room_areas.h"
#include "core/navgraph/room_partition.h"
#include "core/sensors/sensor_types.h"

namespace seekmap::daemon {

// What the API serves about the map, derived from the mapping state off the
// real-time loop (on the map-products worker) and published as an
// immutable snapshot: the occupancy grid at the optimised poses, the
// navigation graph with its rooms, each room's area and outline.
struct MapProducts {
  // Increases with every publication.
  uint64_t version = 0;
  // Laser scans integrated when the inputs were taken.
  uint64_t laser_scans = 0;
  // Empty (width 0) without SLAM or before the first scan.
  mapping::OccupancyGrid grid;
  navgraph::NavGraph graph;
  navgraph::RoomPartition rooms;
  navgraph::RoomAreas areas;
  // Room of the robot's current graph node (invalid when none).
  navgraph::RoomId robot_room;
  int dropped_doors = 0;
  sensors::Pose2 robot_pose;
};

// Inputs captured on the mapping thread.
struct MapProductsInputs {
  uint64_t laser_scans = 0;
  navgraph::NavGraph graph;
  navgraph::RoomPartition rooms;
  navgraph::NodeId robot_node;
  int dropped_doors = 0;
  sensors::Pose2 robot_pose;
};

// Cell values of mapping::OccupancyGrid below this percentage are free for
// room areas (map_server's free_thresh 0.196 ~ 20 %).
inline constexpr int kFreeBelowPercent = 20;

// Where the grid comes from: MapBuilder::RenderOccupancyGrid while mapping
// (slow: about 1 s for the whole Intel log), the localizer's fixed grid
// while localising. Empty = no grid.
using GridSource = std::function<mapping::OccupancyGrid()>;

// Takes the grid (no grid, no areas) and assigns the rooms' areas. Run off
// the real-time loops.
MapProducts BuildMapProducts(MapProductsInputs inputs, const GridSource& grid, uint64_t version);

// The navgraph grid view (free = known and below kFreeBelowPercent).
navgraph::OccupancyGrid ToNavGrid(const mapping::OccupancyGrid& grid);

}  // namespace seekmap::daemon

#endif  // SEEKMAP_DAEMON_MAP_PRODUCTS_H_
