#include "core/mapping/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace seekmap::mapping {

OccupancyGrid ToOccupancyGrid(const slam::ProbabilityGrid& grid) {
  OccupancyGrid out;
  out.resolution_m = grid.resolution_m();
  int min_i = grid.width(), min_j = grid.height(), max_i = -1, max_j = -1;
  for (int j = 0; j < grid.height(); ++j) {
    for (int i = 0; i < grid.width(); ++i) {
      if (!grid.IsKnown({i, j})) continue;
      min_i = std::min(min_i, i);
      max_i = std::max(max_i, i);
      min_j = std::min(min_j, j);
      max_j = std::max(max_j, j);
    }
  }
  if (max_i < 0) {
    out.origin = grid.origin();
    return out;
  }
  out.width = max_i - min_i + 1;
  out.height = max_j - min_j + 1;
  out.origin = grid.origin() + Eigen::Vector2d(min_i, min_j) * grid.resolution_m();
  out.cells.resize(static_cast<size_t>(out.width) * out.height);
  for (int j = 0; j < out.height; ++j) {
    for (int i = 0; i < out.width; ++i) {
      const Eigen::Array2i cell(i + min_i, j + min_j);
      out.cells[static_cast<size_t>(j) * out.width + i] =
          grid.IsKnown(cell) ? static_cast<int8_t>(std::lround(100.0 * grid.GetProbability(cell)))
                             : OccupancyGrid::kUnknown;
    }
  }
  return out;
}

slam::ProbabilityGrid RenderProbabilityGrid(
    const std::vector<std::pair<const slam::RangeData*, Rigid2>>& range_data, double resolution_m,
    const slam::RangeDataInserterOptions& inserter_options) {
  if (range_data.empty()) return slam::ProbabilityGrid(resolution_m, Eigen::Vector2f::Zero(), 1);
  // Size the grid for everything up front: growing by doubling would copy
  // it several times and could end up 4x too large (fr-clinic: 430 m).
  Eigen::Vector2f lo = Eigen::Vector2f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector2f hi = -lo;
  for (const auto& [data, pose] : range_data) {
    for (const auto* cloud : {&data->returns, &data->misses}) {
      for (const Eigen::Vector2f& p : *cloud) {
        const Eigen::Vector2f q = pose * p;
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
    }
    const Eigen::Vector2f o = pose * data->origin;
    lo = lo.cwiseMin(o);
    hi = hi.cwiseMax(o);
  }
  const Eigen::Vector2f extent = (hi - lo) / static_cast<float>(resolution_m);
  const int size = static_cast<int>(std::ceil(std::max(extent.x(), extent.y()))) + 8;
  slam::ProbabilityGrid grid(resolution_m, 0.5f * (lo + hi), size);
  const slam::RangeDataInserter inserter(inserter_options);
  for (const auto& [data, pose] : range_data) {
    inserter.Insert(slam::TransformRangeData(*data, pose), &grid);
  }
  grid.CropToKnownCells();
  return grid;
}

OccupancyGrid RenderOccupancyGrid(
    const std::vector<std::pair<const slam::RangeData*, Rigid2>>& range_data, double resolution_m,
    const slam::RangeDataInserterOptions& inserter_options) {
  if (range_data.empty()) {
    OccupancyGrid empty;
    empty.resolution_m = resolution_m;
    return empty;
  }
  return ToOccupancyGrid(RenderProbabilityGrid(range_data, resolution_m, inserter_options));
}

}  // namespace seekmap::mapping
