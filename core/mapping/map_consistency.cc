#include "core/mapping/map_consistency.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <utility>

#include "core/common/check.h"

namespace seekmap::mapping {
namespace {

// Hit and pass-through counts per cell of two sets of nodes, all of them
// and a window of them, in 32 x 32 tiles allocated where rays go. Each
// node counts a cell once (a hit before a pass). Counts are 16 bits with
// wrap-around: all - window is exact while the true difference is below
// 65536 nodes per cell.
class CountGrid {
 public:
  enum Set { kAll = 0, kWindow = 1 };
  static constexpr int kTileBits = 5;
  static constexpr int kTileSize = 1 << kTileBits;

  CountGrid(Eigen::Vector2d origin, double resolution_m, int width_tiles, int height_tiles)
      : origin_(origin),
        resolution_m_(resolution_m),
        width_tiles_(width_tiles),
        height_tiles_(height_tiles),
        tiles_(static_cast<size_t>(width_tiles) * height_tiles) {}

  Eigen::Array2i CellOf(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::floor((p.x() - origin_.x()) / resolution_m_)),
            static_cast<int>(std::floor((p.y() - origin_.y()) / resolution_m_))};
  }
  // Counts of all nodes minus the window's; (0, 0) where no ray went.
  std::pair<int, int> HitsAndPassesOutsideWindow(int i, int j) const {
    const Tile* tile = tiles_[TileIndex(i, j)].get();
    if (tile == nullptr) return {0, 0};
    const Cell& c = tile->cells[CellIndex(i, j)];
    return {static_cast<uint16_t>(c.hits[kAll] - c.hits[kWindow]),
            static_cast<uint16_t>(c.passes[kAll] - c.passes[kWindow])};
  }

  // The window's own counts.
  std::pair<int, int> HitsAndPassesInWindow(int i, int j) const {
    const Tile* tile = tiles_[TileIndex(i, j)].get();
    if (tile == nullptr) return {0, 0};
    const Cell& c = tile->cells[CellIndex(i, j)];
    return {c.hits[kWindow], c.passes[kWindow]};
  }

  // Adds (sign +1) or removes (sign -1) one node's range data at `pose`.
  void Apply(const slam::RangeData& data, const Rigid2& pose, Set set, int sign) {
    ++token_;
    const Eigen::Array2i start = CellOf(pose * Eigen::Vector2d(data.origin.cast<double>()));
    for (const Eigen::Vector2f& p : data.returns) {
      Cell& c = Touch(CellOf(pose * Eigen::Vector2d(p.cast<double>())));
      if (c.stamp == token_) continue;
      c.stamp = token_;
      c.hits[set] = static_cast<uint16_t>(c.hits[set] + sign);
    }
    for (const Eigen::Vector2f& p : data.returns) {
      Pass(start, CellOf(pose * Eigen::Vector2d(p.cast<double>())), /*include_end=*/false, set,
           sign);
    }
    for (const Eigen::Vector2f& p : data.misses) {
      Pass(start, CellOf(pose * Eigen::Vector2d(p.cast<double>())), /*include_end=*/true, set,
           sign);
    }
  }

 private:
  struct Cell {
    uint16_t hits[2] = {0, 0};
    uint16_t passes[2] = {0, 0};
    uint32_t stamp = 0;
  };
  struct Tile {
    Cell cells[kTileSize * kTileSize];
  };
  size_t TileIndex(int i, int j) const {
    SEEKMAP_DCHECK(i >= 0 && j >= 0 && (i >> kTileBits) < width_tiles_ &&
                   (j >> kTileBits) < height_tiles_);
    return static_cast<size_t>(j >> kTileBits) * width_tiles_ + (i >> kTileBits);
  }
  static size_t CellIndex(int i, int j) {
    return static_cast<size_t>(j & (kTileSize - 1)) * kTileSize + (i & (kTileSize - 1));
  }
  Cell& Touch(const Eigen::Array2i& cell) {
    std::unique_ptr<Tile>& tile = tiles_[TileIndex(cell.x(), cell.y())];
    if (tile == nullptr) tile = std::make_unique<Tile>();
    return tile->cells[CellIndex(cell.x(), cell.y())];
  }
  // Bresenham from `a` to `b`.
  void Pass(Eigen::Array2i a, const Eigen::Array2i& b, bool include_end, Set set, int sign) {
    const int dx = std::abs(b.x() - a.x()), sx = a.x() < b.x() ? 1 : -1;
    const int dy = -std::abs(b.y() - a.y()), sy = a.y() < b.y() ? 1 : -1;
    int err = dx + dy;
    while (true) {
      const bool at_end = a.x() == b.x() && a.y() == b.y();
      if (at_end && !include_end) return;
      Cell& c = Touch(a);
      if (c.stamp != token_) {
        c.stamp = token_;
        c.passes[set] = static_cast<uint16_t>(c.passes[set] + sign);
      }
      if (at_end) return;
      const int e2 = 2 * err;
      if (e2 >= dy) {
        err += dy;
        a.x() += sx;
      }
      if (e2 <= dx) {
        err += dx;
        a.y() += sy;
      }
    }
  }

  Eigen::Vector2d origin_;
  double resolution_m_;
  int width_tiles_;
  int height_tiles_;
  std::vector<std::unique_ptr<Tile>> tiles_;
  uint32_t token_ = 0;
};

enum class CellState { kUnknown, kOccupied, kFree };

CellState Classify(int hits, int passes, int min_free_observations) {
  if (hits > 0 && 3 * hits >= passes) return CellState::kOccupied;
  if (passes >= min_free_observations && 10 * hits <= passes) return CellState::kFree;
  return CellState::kUnknown;
}

}  // namespace

bool MapConsistencyOptions::IsValid(std::string* error) const {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    *error = "resolution_m: must be finite and > 0";
    return false;
  }
  if (!(block_duration_s > 0.0) || !std::isfinite(block_duration_s)) {
    *error = "block_duration_s: must be finite and > 0";
    return false;
  }
  if (excluded_neighbour_blocks < 0) {
    *error = "excluded_neighbour_blocks: must be >= 0";
    return false;
  }
  if (tolerance_cells < 0) {
    *error = "tolerance_cells: must be >= 0";
    return false;
  }
  if (min_free_observations < 1) {
    *error = "min_free_observations: must be >= 1";
    return false;
  }
  if (min_static_hits < 0) {
    *error = "min_static_hits: must be >= 0";
    return false;
  }
  if (!(max_tiles >= 1.0)) {
    *error = "max_tiles: must be >= 1";
    return false;
  }
  if (min_tested_per_block < 0) {
    *error = "min_tested_per_block: must be >= 0";
    return false;
  }
  return true;
}

MapConsistency EvaluateConsistency(const FrozenMap& map, const MapConsistencyOptions& options,
                                   std::vector<Eigen::Vector2d>* contradictions) {
  std::vector<ConsistencyNode> nodes;
  nodes.reserve(map.nodes.size());
  for (const FrozenMapNode& node : map.nodes) {
    nodes.push_back({node.timestamp_s, node.pose, &node.range_data});
  }
  return EvaluateConsistency(nodes, options, contradictions);
}

MapConsistency EvaluateConsistency(const std::vector<ConsistencyNode>& input,
                                   const MapConsistencyOptions& options,
                                   std::vector<Eigen::Vector2d>* contradictions) {
  std::string error;
  SEEKMAP_CHECK(options.IsValid(&error), "%s", error.c_str());
  MapConsistency result;
  // In time order (a stored map's nodes are; a hand-made one may not be).
  std::vector<const ConsistencyNode*> nodes;
  nodes.reserve(input.size());
  for (const ConsistencyNode& node : input) {
    const bool finite = std::isfinite(node.timestamp_s) && std::isfinite(node.pose.x) &&
                        std::isfinite(node.pose.y) && std::isfinite(node.pose.theta);
    if (finite && node.range_data != nullptr) nodes.push_back(&node);
  }
  if (nodes.empty()) return result;
  std::stable_sort(nodes.begin(), nodes.end(),
                   [](const ConsistencyNode* a, const ConsistencyNode* b) {
                     return a->timestamp_s < b->timestamp_s;
                   });

  // Bounding box of every ray, with a margin for the tolerance.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  auto extend = [&](const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const ConsistencyNode* node : nodes) {
    const slam::RangeData& data = *node->range_data;
    extend(node->pose * Eigen::Vector2d(data.origin.cast<double>()));
    for (const Eigen::Vector2f& p : data.returns)
      extend(node->pose * Eigen::Vector2d(p.cast<double>()));
    for (const Eigen::Vector2f& p : data.misses)
      extend(node->pose * Eigen::Vector2d(p.cast<double>()));
  }
  const double margin = (options.tolerance_cells + 2) * options.resolution_m;
  lo -= Eigen::Vector2d::Constant(margin);
  hi += Eigen::Vector2d::Constant(margin);
  const double tile_m = CountGrid::kTileSize * options.resolution_m;
  const double width_tiles = std::ceil((hi.x() - lo.x()) / tile_m);
  const double height_tiles = std::ceil((hi.y() - lo.y()) / tile_m);
  if (!(width_tiles * height_tiles <= options.max_tiles)) {
    result.too_large = true;
    return result;
  }
  CountGrid counts(lo, options.resolution_m, static_cast<int>(width_tiles),
                   static_cast<int>(height_tiles));
  for (const ConsistencyNode* node : nodes) {
    counts.Apply(*node->range_data, node->pose, CountGrid::kAll, +1);
  }

  std::vector<int64_t> block_of(nodes.size());
  for (size_t n = 0; n < nodes.size(); ++n) {
    block_of[n] = static_cast<int64_t>(std::floor(
        (nodes[n]->timestamp_s - nodes.front()->timestamp_s) / options.block_duration_s));
  }

  const int k = options.excluded_neighbour_blocks;
  const int r = options.tolerance_cells;
  size_t window_lo = 0, window_hi = 0;  // nodes [window_lo, window_hi) are in `window`
  size_t n = 0;
  while (n < nodes.size()) {
    const int64_t b = block_of[n];
    while (window_hi < nodes.size() && block_of[window_hi] <= b + k) {
      counts.Apply(*nodes[window_hi]->range_data, nodes[window_hi]->pose, CountGrid::kWindow, +1);
      ++window_hi;
    }
    while (block_of[window_lo] < b - k) {
      counts.Apply(*nodes[window_lo]->range_data, nodes[window_lo]->pose, CountGrid::kWindow, -1);
      ++window_lo;
    }
    BlockConsistency block;
    block.start_s = nodes[n]->timestamp_s;
    for (; n < nodes.size() && block_of[n] == b; ++n) {
      ++block.nodes;
      for (const Eigen::Vector2f& p : nodes[n]->range_data->returns) {
        const Eigen::Vector2d point = nodes[n]->pose * Eigen::Vector2d(p.cast<double>());
        const Eigen::Array2i cell = counts.CellOf(point);
        {
          const auto [hits, passes] = counts.HitsAndPassesInWindow(cell.x(), cell.y());
          if (!(hits >= options.min_static_hits && hits >= passes)) continue;
        }
        bool occupied = false, all_free = true;
        for (int dj = -r; dj <= r && !occupied; ++dj) {
          for (int di = -r; di <= r && !occupied; ++di) {
            const int i = cell.x() + di, j = cell.y() + dj;
            const auto [hits, passes] = counts.HitsAndPassesOutsideWindow(i, j);
            const CellState state = Classify(hits, passes, options.min_free_observations);
            occupied = state == CellState::kOccupied;
            all_free = all_free && state == CellState::kFree;
          }
        }
        if (occupied) {
          ++block.agreeing;
        } else if (all_free) {
          ++block.contradicting;
          if (contradictions != nullptr) contradictions->push_back(point);
        }
      }
    }
    result.agreeing += block.agreeing;
    result.contradicting += block.contradicting;
    const int64_t tested = block.agreeing + block.contradicting;
    if (tested > 0 && tested >= options.min_tested_per_block) {
      const double ratio = static_cast<double>(block.contradicting) / tested;
      if (result.worst_block < 0 || ratio > result.worst_block_ratio) {
        result.worst_block = static_cast<int>(result.per_block.size());
        result.worst_block_ratio = ratio;
      }
    }
    result.per_block.push_back(block);
  }
  result.blocks = static_cast<int>(result.per_block.size());
  if (result.worst_block >= 0) {
    result.worst_block_offset_s =
        result.per_block[result.worst_block].start_s - result.per_block.front().start_s;
  }
  const int64_t tested = result.agreeing + result.contradicting;
  result.contradiction_ratio =
      tested > 0 ? static_cast<double>(result.contradicting) / tested : 0.0;
  return result;
}

}  // namespace seekmap::mapping
