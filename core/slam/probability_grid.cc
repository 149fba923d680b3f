#include "core/slam/probability_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"

namespace seekmap::slam {
namespace {

constexpr float kProbabilityPerValue =
    (kMaxProbability - kMinProbability) / static_cast<float>(kMaxValue - 1);

// Catmull-Rom cubic through p1 (t = 0) and p2 (t = 1) with derivative
// estimates from p0 and p3; identical to ceres::CubicHermiteSpline.
inline void Cubic(double p0, double p1, double p2, double p3, double t, double* f, double* df) {
  const double a = 0.5 * (-p0 + 3.0 * p1 - 3.0 * p2 + p3);
  const double b = 0.5 * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3);
  const double c = 0.5 * (-p0 + p2);
  *f = ((a * t + b) * t + c) * t + p1;
  *df = (3.0 * a * t + 2.0 * b) * t + c;
}

}  // namespace

float ValueToProbability(uint16_t value) {
  value &= static_cast<uint16_t>(~kUpdateMarker);
  if (value == kUnknownValue) return kMinProbability;
  return kMinProbability + static_cast<float>(value - 1) * kProbabilityPerValue;
}

uint16_t ProbabilityToValue(float probability) {
  const float p = std::clamp(probability, kMinProbability, kMaxProbability);
  return static_cast<uint16_t>(std::lround((p - kMinProbability) / kProbabilityPerValue) + 1);
}

std::vector<uint16_t> ComputeLookupTableToApplyOdds(float odds) {
  std::vector<uint16_t> table(kUpdateMarker);
  table[0] = ProbabilityToValue(ProbabilityFromOdds(odds)) + kUpdateMarker;
  for (int value = 1; value < kUpdateMarker; ++value) {
    table[value] = ProbabilityToValue(ProbabilityFromOdds(
                       odds * Odds(ValueToProbability(static_cast<uint16_t>(value))))) +
                   kUpdateMarker;
  }
  return table;
}

ProbabilityGrid::ProbabilityGrid(double resolution_m, const Eigen::Vector2f& center,
                                 int initial_size_cells)
    : resolution_m_(resolution_m),
      width_(std::max(initial_size_cells, 2)),
      height_(std::max(initial_size_cells, 2)),
      cells_(static_cast<size_t>(width_) * height_, kUnknownValue) {
  SEEKMAP_CHECK(resolution_m > 0.0);
  // Align the origin to a multiple of the resolution so that grids of the
  // same resolution share cell boundaries.
  origin_ = Eigen::Vector2d(std::floor(center.x() / resolution_m) - width_ / 2,
                            std::floor(center.y() / resolution_m) - height_ / 2) *
            resolution_m;
}

Eigen::Array2i ProbabilityGrid::CellIndex(const Eigen::Vector2f& point) const {
  return Eigen::Array2i(static_cast<int>(std::floor((point.x() - origin_.x()) / resolution_m_)),
                        static_cast<int>(std::floor((point.y() - origin_.y()) / resolution_m_)));
}

Eigen::Vector2f ProbabilityGrid::CellCenter(const Eigen::Array2i& cell) const {
  return Eigen::Vector2f(static_cast<float>(origin_.x() + (cell.x() + 0.5) * resolution_m_),
                         static_cast<float>(origin_.y() + (cell.y() + 0.5) * resolution_m_));
}

void ProbabilityGrid::SetProbability(const Eigen::Array2i& cell, float probability) {
  const Eigen::Vector2f center = CellCenter(cell);
  const Eigen::Array2i offset = GrowToInclude(center, center, 0);
  cells_[Index(cell + offset)] = ProbabilityToValue(probability);
}

void ProbabilityGrid::FinishUpdate() {
  for (int index : update_indices_) cells_[index] -= kUpdateMarker;
  update_indices_.clear();
}

Eigen::Array2i ProbabilityGrid::GrowToInclude(const Eigen::Vector2f& min_corner,
                                              const Eigen::Vector2f& max_corner, int margin_cells) {
  SEEKMAP_CHECK(update_indices_.empty(), "growing would invalidate the update indices");
  const Eigen::Array2i lo = CellIndex(min_corner) - margin_cells;
  const Eigen::Array2i hi = CellIndex(max_corner) + margin_cells;
  int off_x = 0, off_y = 0, new_width = width_, new_height = height_;
  while (lo.x() + off_x < 0 || hi.x() + off_x >= new_width) {
    off_x += new_width / 2;
    new_width *= 2;
  }
  while (lo.y() + off_y < 0 || hi.y() + off_y >= new_height) {
    off_y += new_height / 2;
    new_height *= 2;
  }
  if (new_width == width_ && new_height == height_) return Eigen::Array2i::Zero();
  std::vector<uint16_t> cells(static_cast<size_t>(new_width) * new_height, kUnknownValue);
  for (int j = 0; j < height_; ++j) {
    std::copy_n(cells_.begin() + static_cast<size_t>(j) * width_, width_,
                cells.begin() + static_cast<size_t>(j + off_y) * new_width + off_x);
  }
  cells_.swap(cells);
  width_ = new_width;
  height_ = new_height;
  origin_ -= Eigen::Vector2d(off_x, off_y) * resolution_m_;
  return Eigen::Array2i(off_x, off_y);
}

void ProbabilityGrid::CropToKnownCells(int margin_cells) {
  SEEKMAP_CHECK(update_indices_.empty());
  int min_x = width_, min_y = height_, max_x = -1, max_y = -1;
  for (int j = 0; j < height_; ++j) {
    const uint16_t* row = cells_.data() + static_cast<size_t>(j) * width_;
    for (int i = 0; i < width_; ++i) {
      if (row[i] == kUnknownValue) continue;
      min_x = std::min(min_x, i);
      max_x = std::max(max_x, i);
      min_y = std::min(min_y, j);
      max_y = std::max(max_y, j);
    }
  }
  std::vector<int>().swap(update_indices_);
  if (max_x < 0) return;
  min_x = std::max(0, min_x - margin_cells);
  min_y = std::max(0, min_y - margin_cells);
  max_x = std::min(width_ - 1, max_x + margin_cells);
  max_y = std::min(height_ - 1, max_y + margin_cells);
  const int new_width = max_x - min_x + 1;
  const int new_height = max_y - min_y + 1;
  std::vector<uint16_t> cells(static_cast<size_t>(new_width) * new_height);
  for (int j = 0; j < new_height; ++j) {
    std::copy_n(cells_.begin() + static_cast<size_t>(j + min_y) * width_ + min_x, new_width,
                cells.begin() + static_cast<size_t>(j) * new_width);
  }
  cells_.swap(cells);
  width_ = new_width;
  height_ = new_height;
  origin_ += Eigen::Vector2d(min_x, min_y) * resolution_m_;
}

int ProbabilityGrid::NumKnownCells() const {
  return static_cast<int>(
      std::count_if(cells_.begin(), cells_.end(), [](uint16_t v) { return v != kUnknownValue; }));
}

double InterpolateProbability(const ProbabilityGrid& grid, double x, double y,
                              double* dprobability_dx, double* dprobability_dy) {
  const double inv_resolution = 1.0 / grid.resolution_m();
  // Continuous cell coordinates with cell centres at integers.
  const double u = (x - grid.origin().x()) * inv_resolution - 0.5;
  const double v = (y - grid.origin().y()) * inv_resolution - 0.5;
  const int i0 = static_cast<int>(std::floor(u));
  const int j0 = static_cast<int>(std::floor(v));
  const double tu = u - i0;
  const double tv = v - j0;
  double samples[4][4];
  if (i0 >= 1 && j0 >= 1 && i0 + 2 < grid.width() && j0 + 2 < grid.height()) {
    const uint16_t* row = grid.data() + static_cast<size_t>(j0 - 1) * grid.width() + (i0 - 1);
    for (int r = 0; r < 4; ++r, row += grid.width()) {
      for (int c = 0; c < 4; ++c) samples[r][c] = ValueToProbability(row[c]);
    }
  } else {
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        samples[r][c] = grid.GetProbability(Eigen::Array2i(i0 - 1 + c, j0 - 1 + r));
      }
    }
  }
  double f_row[4], df_row[4];
  for (int r = 0; r < 4; ++r) {
    Cubic(samples[r][0], samples[r][1], samples[r][2], samples[r][3], tu, &f_row[r], &df_row[r]);
  }
  double f, df_dv, df_du, unused;
  Cubic(f_row[0], f_row[1], f_row[2], f_row[3], tv, &f, &df_dv);
  if (dprobability_dx != nullptr) {
    Cubic(df_row[0], df_row[1], df_row[2], df_row[3], tv, &df_du, &unused);
    *dprobability_dx = df_du * inv_resolution;
  }
  if (dprobability_dy != nullptr) *dprobability_dy = df_dv * inv_resolution;
  return f;
}

bool RangeDataInserterOptions::IsValid(std::string* error) const {
  if (!(hit_probability > 0.5 && hit_probability < 1.0)) {
    if (error) *error = absl::StrCat("hit_probability must be in (0.5, 1), got ", hit_probability);
    return false;
  }
  if (!(free_space_margin_m >= 0.0)) {
    if (error) *error = absl::StrCat("free_space_margin_m must be >= 0, got ", free_space_margin_m);
    return false;
  }
  if (!(miss_probability > 0.0 && miss_probability < 0.5)) {
    if (error) {
      *error = absl::StrCat("miss_probability must be in (0, 0.5), got ", miss_probability);
    }
    return false;
  }
  return true;
}

RangeDataInserter::RangeDataInserter(const RangeDataInserterOptions& options)
    : options_(options),
      hit_table_(ComputeLookupTableToApplyOdds(Odds(static_cast<float>(options.hit_probability)))),
      miss_table_(
          ComputeLookupTableToApplyOdds(Odds(static_cast<float>(options.miss_probability)))) {}

namespace {

// Amanatides & Woo (1987) traversal from `begin` to `end` (continuous cell
// coordinates), applying `table` to every cell on the way; the end cell
// only if `include_end`.
void CastRay(const Eigen::Vector2f& begin, const Eigen::Vector2f& end, bool include_end,
             const std::vector<uint16_t>& table, ProbabilityGrid* grid) {
  Eigen::Array2i cell(static_cast<int>(std::floor(begin.x())),
                      static_cast<int>(std::floor(begin.y())));
  const Eigen::Array2i end_cell(static_cast<int>(std::floor(end.x())),
                                static_cast<int>(std::floor(end.y())));
  const float dx = end.x() - begin.x();
  const float dy = end.y() - begin.y();
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const int step_x = dx > 0.f ? 1 : -1;
  const int step_y = dy > 0.f ? 1 : -1;
  const float t_delta_x = dx != 0.f ? 1.f / std::abs(dx) : kInf;
  const float t_delta_y = dy != 0.f ? 1.f / std::abs(dy) : kInf;
  float t_max_x = dx > 0.f   ? (cell.x() + 1 - begin.x()) * t_delta_x
                  : dx < 0.f ? (begin.x() - cell.x()) * t_delta_x
                             : kInf;
  float t_max_y = dy > 0.f   ? (cell.y() + 1 - begin.y()) * t_delta_y
                  : dy < 0.f ? (begin.y() - cell.y()) * t_delta_y
                             : kInf;
  const int num_steps = std::abs(end_cell.x() - cell.x()) + std::abs(end_cell.y() - cell.y());
  for (int k = 0; k < num_steps; ++k) {
    if (grid->Contains(cell)) grid->ApplyLookupTable(cell, table);
    if (t_max_x < t_max_y) {
      cell.x() += step_x;
      t_max_x += t_delta_x;
    } else {
      cell.y() += step_y;
      t_max_y += t_delta_y;
    }
  }
  if (include_end && grid->Contains(cell)) grid->ApplyLookupTable(cell, table);
}

}  // namespace

void RangeDataInserter::Insert(const RangeData& range_data, ProbabilityGrid* grid) const {
  Eigen::Vector2f lo = range_data.origin, hi = range_data.origin;
  for (const auto& p : range_data.returns) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (const auto& p : range_data.misses) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  grid->GrowToInclude(lo, hi, 2);

  const float inv_resolution = static_cast<float>(1.0 / grid->resolution_m());
  const Eigen::Vector2f grid_origin = grid->origin().cast<float>();
  auto to_cells = [&](const Eigen::Vector2f& p) -> Eigen::Vector2f {
    return (p - grid_origin) * inv_resolution;
  };
  for (const auto& p : range_data.returns) grid->ApplyLookupTable(grid->CellIndex(p), hit_table_);
  if (options_.insert_free_space) {
    const Eigen::Vector2f begin = to_cells(range_data.origin);
    const float margin_cells = static_cast<float>(options_.free_space_margin_m) * inv_resolution;
    for (const auto& p : range_data.returns) {
      Eigen::Vector2f end = to_cells(p);
      if (margin_cells > 0.f) {
        const float length = (end - begin).norm();
        if (length <= margin_cells) continue;
        end = begin + (end - begin) * ((length - margin_cells) / length);
        CastRay(begin, end, /*include_end=*/true, miss_table_, grid);
      } else {
        CastRay(begin, end, /*include_end=*/false, miss_table_, grid);
      }
    }
    for (const auto& p : range_data.misses) {
      CastRay(begin, to_cells(p), /*include_end=*/true, miss_table_, grid);
    }
  }
  grid->FinishUpdate();
}

}  // namespace seekmap::slam
