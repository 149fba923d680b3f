#include "daemon/map_products.h"

#include <utility>

#include "core/mapping/map_builder.h"

namespace seekmap::daemon {

navgraph::OccupancyGrid ToNavGrid(const mapping::OccupancyGrid& grid) {
  navgraph::OccupancyGrid out;
  out.width = grid.width;
  out.height = grid.height;
  out.resolution_m = grid.resolution_m;
  out.origin_x_m = grid.origin.x();
  out.origin_y_m = grid.origin.y();
  out.free.resize(grid.cells.size());
  for (size_t i = 0; i < grid.cells.size(); ++i) {
    const int8_t v = grid.cells[i];
    out.free[i] = (v != mapping::OccupancyGrid::kUnknown && v < kFreeBelowPercent) ? 1 : 0;
  }
  return out;
}

MapProducts BuildMapProducts(MapProductsInputs inputs, const GridSource& grid, uint64_t version) {
  MapProducts out;
  out.version = version;
  out.laser_scans = inputs.laser_scans;
  out.robot_pose = inputs.robot_pose;
  out.dropped_doors = inputs.dropped_doors;
  if (grid) out.grid = grid();
  if (out.grid.width > 0 && out.grid.height > 0) {
    // Seed-only rooms (the graph's partition, stable ids); the evaluation's
    // map cues are not applied here because the extra rooms they create do
    // not keep their ids from one update to the next.
    out.areas = navgraph::AssignRoomAreas(ToNavGrid(out.grid), inputs.graph, inputs.rooms);
  }
  out.robot_room =
      inputs.robot_node.valid() ? inputs.rooms.RoomOfNode(inputs.robot_node) : navgraph::RoomId();
  out.graph = std::move(inputs.graph);
  out.rooms = std::move(inputs.rooms);
  return out;
}

}  // namespace seekmap::daemon
