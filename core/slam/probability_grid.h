#ifndef SEEKMAP_CORE_SLAM_PROBABILITY_GRID_H_
#define SEEKMAP_CORE_SLAM_PROBABILITY_GRID_H_

#include <cstdint>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "core/slam/range_data.h"

namespace seekmap::slam {

// Occupancy probabilities are clamped to [kMinProbability, kMaxProbability]
// (Hess et al. 2016, Sec. IV-B) and stored as 15-bit values: 0 = unknown,
// 1..kMaxValue map linearly onto [kMinProbability, kMaxProbability]. Bit 15
// (kUpdateMarker) flags a cell already updated by the current insertion.
inline constexpr float kMinProbability = 0.1f;
inline constexpr float kMaxProbability = 0.9f;
inline constexpr uint16_t kUnknownValue = 0;
inline constexpr uint16_t kMaxValue = 32767;
inline constexpr uint16_t kUpdateMarker = 1u << 15;

inline float Odds(float probability) { return probability / (1.f - probability); }
inline float ProbabilityFromOdds(float odds) { return odds / (odds + 1.f); }

// Value 0 (unknown) reads as kMinProbability, as in Cartographer's matchers.
float ValueToProbability(uint16_t value);
uint16_t ProbabilityToValue(float probability);

// The table T with T[v] = value of clamp(odds^-1(odds(v) * odds)) +
// kUpdateMarker for the 2^15 unmarked values v; an unknown cell becomes the
// probability of `odds` itself (Hess et al. 2016, Sec. IV-B, eq. (2)).
std::vector<uint16_t> ComputeLookupTableToApplyOdds(float odds);

// A 2D grid of occupancy probabilities in some frame (metres) that grows
// to include whatever is inserted. Cell (i, j) covers
// [origin + (i, j) * resolution, origin + (i + 1, j + 1) * resolution);
// storage is row-major in j (index = j * width + i). Growing keeps cell
// size and alignment, so stored cells keep their world positions.
//
// Not thread-safe; copies are deep.
class ProbabilityGrid {
 public:
  // A grid of `initial_size_cells`^2 unknown cells centred on `center`.
  ProbabilityGrid(double resolution_m, const Eigen::Vector2f& center, int initial_size_cells = 100);

  double resolution_m() const { return resolution_m_; }
  // World position of the lower-left corner of cell (0, 0).
  const Eigen::Vector2d& origin() const { return origin_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const uint16_t* data() const { return cells_.data(); }

  Eigen::Array2i CellIndex(const Eigen::Vector2f& point) const;
  Eigen::Vector2f CellCenter(const Eigen::Array2i& cell) const;
  bool Contains(const Eigen::Array2i& cell) const {
    return cell.x() >= 0 && cell.y() >= 0 && cell.x() < width_ && cell.y() < height_;
  }
  // Raw value (0 = unknown) without the update marker; 0 outside the grid.
  uint16_t Value(const Eigen::Array2i& cell) const {
    return Contains(cell) ? cells_[Index(cell)] & ~kUpdateMarker : kUnknownValue;
  }
  // kMinProbability for unknown cells and cells outside the grid.
  float GetProbability(const Eigen::Array2i& cell) const { return ValueToProbability(Value(cell)); }
  bool IsKnown(const Eigen::Array2i& cell) const { return Value(cell) != kUnknownValue; }
  // Sets a cell, growing the grid if needed (for tests and synthetic maps).
  void SetProbability(const Eigen::Array2i& cell, float probability);

  // Applies an odds lookup table to `cell`, which must be inside the grid,
  // unless the cell was already updated since the last FinishUpdate().
  // Returns whether it changed.
  bool ApplyLookupTable(const Eigen::Array2i& cell, const std::vector<uint16_t>& table) {
    const int index = Index(cell);
    uint16_t& value = cells_[index];
    if (value >= kUpdateMarker) return false;
    update_indices_.push_back(index);
    value = table[value];
    return true;
  }
  // Clears the update markers of the current insertion.
  void FinishUpdate();

  // Grows (by doubling, centred) until the point lies at least
  // `margin_cells` inside. Must not be called between ApplyLookupTable()
  // and FinishUpdate(). Returns the cell offset the old content moved by.
  Eigen::Array2i GrowToInclude(const Eigen::Vector2f& min_corner, const Eigen::Vector2f& max_corner,
                               int margin_cells = 1);

  // Shrinks the grid to the bounding box of its known cells plus
  // `margin_cells` (alignment and every known value kept; an all-unknown
  // grid is left alone) and frees the scratch space of insertions. For
  // finished submaps: a grid that grew by doubling is mostly unknown.
  void CropToKnownCells(int margin_cells = 1);
  // Bytes held by the cells and scratch buffers.
  size_t MemoryBytes() const {
    return cells_.capacity() * sizeof(uint16_t) + update_indices_.capacity() * sizeof(int);
  }

  // Number of known cells (linear scan; for tests and statistics).
  int NumKnownCells() const;

 private:
  int Index(const Eigen::Array2i& cell) const { return cell.y() * width_ + cell.x(); }

  double resolution_m_;
  Eigen::Vector2d origin_;
  int width_;
  int height_;
  std::vector<uint16_t> cells_;
  std::vector<int> update_indices_;
};

// Probability at a continuous point by bicubic (Catmull-Rom / cubic
// convolution, as ceres::BiCubicInterpolator used by Cartographer's scan
// matcher, Hess et al. 2016, Sec. IV-C) interpolation between cell centres,
// with its gradient (per metre) when the pointers are non-null. Unknown and
// outside cells count as kMinProbability.
double InterpolateProbability(const ProbabilityGrid& grid, double x, double y,
                              double* dprobability_dx, double* dprobability_dy);

struct RangeDataInserterOptions {
  // Probability the cell at a return is occupied (Cartographer: 0.55).
  double hit_probability = 0.55;
  // Probability a cell a ray crossed is occupied (Cartographer: 0.49).
  double miss_probability = 0.49;
  // Whether rays mark free space at all.
  bool insert_free_space = true;
  // Free-space rays towards a return stop this far before it. Misses on
  // the cells just in front of a hit erode the near side of a wall's band
  // of hits (range noise, grazing rays), which moves the wall away from
  // the sensor; with a forward-looking 180 deg laser every wall ahead moves
  // ahead and scan matching under-estimates forward motion (on intel.clf
  // by 2.9% along straight runs with 0, 2.5% with 0.1 m, 4.0% with
  // 0.05 m; a stronger hit_probability helped more, see MapBuilderOptions).
  // Cartographer: 0.
  double free_space_margin_m = 0.0;

  bool IsValid(std::string* error) const;
};

// Inserts range data into a probability grid (Hess et al. 2016, Sec. IV-B):
// each return's cell gets a hit, every other cell a ray from the origin
// crosses (returns: up to but excluding the end cell; misses: including it)
// gets a miss, each cell at most once per insertion (hits win). Rays are
// traversed exactly with Amanatides-Woo voxel traversal.
class RangeDataInserter {
 public:
  explicit RangeDataInserter(const RangeDataInserterOptions& options);

  // `range_data` is in the grid's frame; the grid grows to include it.
  void Insert(const RangeData& range_data, ProbabilityGrid* grid) const;

 private:
  RangeDataInserterOptions options_;
  std::vector<uint16_t> hit_table_;
  std::vector<uint16_t> miss_table_;
};

}  // namespace seekmap::slam

#endif  // SEEKMAP_CORE_SLAM_PROBABILITY_GRID_H_
