#ifndef SEEKMAP_CORE_MAPPING_OCCUPANCY_GRID_H_
#define SEEKMAP_CORE_MAPPING_OCCUPANCY_GRID_H_

#include <cstdint>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "core/common/rigid2.h"
#include "core/slam/probability_grid.h"
#include "core/slam/range_data.h"

namespace seekmap::mapping {

// A 2D occupancy grid in the map frame, nav_msgs/OccupancyGrid style:
// cell (i, j) covers [origin + (i, j) * resolution, origin + (i + 1, j + 1)
// * resolution); storage row-major with row 0 at the BOTTOM (smallest y),
// index = j * width + i. Values: -1 unknown, else occupancy probability in
// percent, 0..100.
struct OccupancyGrid {
  static constexpr int8_t kUnknown = -1;

  double resolution_m = 0.05;
  // World position (metres) of the lower-left corner of cell (0, 0); the
  // grid is axis-aligned (yaw 0).
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  int width = 0;
  int height = 0;
  std::vector<int8_t> cells;

  int8_t at(int i, int j) const { return cells[static_cast<size_t>(j) * width + i]; }
};

// Renders an occupancy grid by inserting every range datum (robot frame)
// at its pose (robot -> map) into a fresh probability grid of
// `resolution_m` with `inserter` (Hess et al. 2016, Sec. IV-B), then
// cropping to the known cells. Pure; O(total ray length / resolution).
// An empty input gives an empty grid (width = height = 0).
OccupancyGrid RenderOccupancyGrid(
    const std::vector<std::pair<const slam::RangeData*, Rigid2>>& range_data, double resolution_m,
    const slam::RangeDataInserterOptions& inserter);

// The probability grid the above renders from (cropped to its known
// cells); a 1x1 unknown grid for an empty input. For scan matching against
// a whole map (localisation).
slam::ProbabilityGrid RenderProbabilityGrid(
    const std::vector<std::pair<const slam::RangeData*, Rigid2>>& range_data, double resolution_m,
    const slam::RangeDataInserterOptions& inserter);

// Converts a probability grid (unknown cells -> -1), cropped to the known
// cells' bounding box.
OccupancyGrid ToOccupancyGrid(const slam::ProbabilityGrid& grid);

}  // namespace seekmap::mapping

#endif  // SEEKMAP_CORE_MAPPING_OCCUPANCY_GRID_H_
