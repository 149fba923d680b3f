#include "core/slam/real_time_correlative_scan_matcher.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"

namespace seekmap::slam {
namespace {

// Scores accumulate max(value, 1): unknown (0) counts as kMinProbability
// like value 1, so the integer sum maps linearly onto the mean probability.
inline int32_t ScoreValue(uint16_t value) { return value > 1 ? value : 1; }

double MeanProbability(int64_t sum, size_t num_points) {
  const double mean_value = static_cast<double>(sum) / static_cast<double>(num_points);
  return kMinProbability +
         (mean_value - 1.0) * (kMaxProbability - kMinProbability) / (kMaxValue - 1);
}

}  // namespace

bool RealTimeCorrelativeScanMatcherOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(linear_search_window_m >= 0.0 && linear_search_window_m <= 5.0)) {
    return fail(
        absl::StrCat("linear_search_window_m must be in [0, 5], got ", linear_search_window_m));
  }
  if (!(angular_search_window_rad >= 0.0 && angular_search_window_rad <= M_PI)) {
    return fail(absl::StrCat("angular_search_window_rad must be in [0, pi], got ",
                             angular_search_window_rad));
  }
  if (!(angular_search_step_rad >= 0.0)) {
    return fail(
        absl::StrCat("angular_search_step_rad must be >= 0, got ", angular_search_step_rad));
  }
  if (!(max_range_for_angular_step_m > 0.0)) {
    return fail(absl::StrCat("max_range_for_angular_step_m must be > 0, got ",
                             max_range_for_angular_step_m));
  }
  if (!(translation_delta_cost_weight >= 0.0)) {
    return fail(absl::StrCat("translation_delta_cost_weight must be >= 0, got ",
                             translation_delta_cost_weight));
  }
  if (!(rotation_delta_cost_weight >= 0.0)) {
    return fail(
        absl::StrCat("rotation_delta_cost_weight must be >= 0, got ", rotation_delta_cost_weight));
  }
  return true;
}

RealTimeCorrelativeScanMatcher::RealTimeCorrelativeScanMatcher(
    const RealTimeCorrelativeScanMatcherOptions& options)
    : options_(options) {
  std::string error;
  SEEKMAP_CHECK(options_.IsValid(&error), "%s", error.c_str());
}

RealTimeCorrelativeScanMatcher::SearchWindow RealTimeCorrelativeScanMatcher::ComputeSearchWindow(
    const PointCloud& points, const ProbabilityGrid& grid) const {
  SearchWindow window;
  const double resolution = grid.resolution_m();
  double step = options_.angular_search_step_rad;
  if (step <= 0.0) {
    float max_range_sq = 0.f;
    for (const auto& p : points) max_range_sq = std::max(max_range_sq, p.squaredNorm());
    const double range = std::clamp(std::sqrt(static_cast<double>(max_range_sq)), resolution,
                                    options_.max_range_for_angular_step_m);
    constexpr double kSafetyMargin = 1.0 - 1e-3;
    step = kSafetyMargin * std::acos(1.0 - resolution * resolution / (2.0 * range * range));
  }
  window.angular_step_rad = step;
  window.num_angles_per_side =
      static_cast<int>(std::ceil(options_.angular_search_window_rad / step));
  if (options_.angular_search_window_rad == 0.0) window.num_angles_per_side = 0;
  window.linear_bound_cells =
      static_cast<int>(std::ceil(options_.linear_search_window_m / resolution));
  return window;
}

double RealTimeCorrelativeScanMatcher::CandidateWeight(int angle_index, int i, int j,
                                                       const SearchWindow& window,
                                                       double resolution_m) const {
  const double cost =
      options_.translation_delta_cost_weight * std::hypot(i, j) * resolution_m +
      options_.rotation_delta_cost_weight * std::abs(angle_index * window.angular_step_rad);
  return std::exp(-cost * cost);
}

template <int kColumns>
void RealTimeCorrelativeScanMatcher::AccumulateRuns(const uint16_t* data, int width, int side,
                                                    int w, size_t n) {
  padded_sums_.assign(static_cast<size_t>(side) * kColumns, 0);
  int32_t* sums = padded_sums_.data();
  for (size_t k = 0; k < n; ++k) {
    const uint16_t* row =
        data + static_cast<ptrdiff_t>(cells_y_[k] - w) * width + (cells_x_[k] - w);
    for (int r = 0; r < side; ++r, row += width) {
      int32_t* out = sums + r * kColumns;
      for (int q = 0; q < kColumns; ++q) out[q] += ScoreValue(row[q]);
    }
  }
}

ScanMatchResult RealTimeCorrelativeScanMatcher::Match(const Rigid2& initial_pose,
                                                      const PointCloud& points,
                                                      const ProbabilityGrid& grid) {
  SEEKMAP_CHECK(!points.empty());
  const SearchWindow window = ComputeSearchWindow(points, grid);
  const int w = window.linear_bound_cells;
  const int side = 2 * w + 1;
  const int width = grid.width();
  const int height = grid.height();
  const uint16_t* data = grid.data();
  const double resolution = grid.resolution_m();
  const float inv_resolution = static_cast<float>(1.0 / resolution);
  // Translation of the initial pose in continuous cell coordinates.
  const float tx = static_cast<float>((initial_pose.x - grid.origin().x()) / resolution);
  const float ty = static_cast<float>((initial_pose.y - grid.origin().y()) / resolution);
  const size_t n = points.size();
  cells_x_.resize(n);
  cells_y_.resize(n);
  sums_.resize(static_cast<size_t>(side) * side);

  ScanMatchResult best;
  best.score = -1.0;
  for (int a = -window.num_angles_per_side; a <= window.num_angles_per_side; ++a) {
    const double theta = initial_pose.theta + a * window.angular_step_rad;
    const float c = static_cast<float>(std::cos(theta)) * inv_resolution;
    const float s = static_cast<float>(std::sin(theta)) * inv_resolution;
    int min_x = std::numeric_limits<int>::max(), max_x = std::numeric_limits<int>::min();
    int min_y = min_x, max_y = max_x;
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector2f& p = points[k];
      const int x = static_cast<int>(std::floor(c * p.x() - s * p.y() + tx));
      const int y = static_cast<int>(std::floor(s * p.x() + c * p.y() + ty));
      cells_x_[k] = x;
      cells_y_[k] = y;
      min_x = std::min(min_x, x);
      max_x = std::max(max_x, x);
      min_y = std::min(min_y, y);
      max_y = std::max(max_y, y);
    }
    std::fill(sums_.begin(), sums_.end(), 0);
    int32_t* sums = sums_.data();
    const int padded = side <= 8 ? 8 : side <= 16 ? 16 : 0;
    if (padded > 0 && min_x - w >= 0 && min_y - w >= 0 && max_x - w + padded <= width &&
        max_y + w < height) {
      // Fast path: the window, padded to 8 or 16 columns so that the
      // compiler unrolls and vectorizes the runs, lies inside the grid.
      if (padded == 8) {
        AccumulateRuns<8>(data, width, side, w, n);
      } else {
        AccumulateRuns<16>(data, width, side, w, n);
      }
      for (int r = 0; r < side; ++r) {
        for (int q = 0; q < side; ++q) sums[r * side + q] = padded_sums_[r * padded + q];
      }
    } else if (min_x - w >= 0 && min_y - w >= 0 && max_x + w < width && max_y + w < height) {
      for (size_t k = 0; k < n; ++k) {
        const uint16_t* row =
            data + static_cast<ptrdiff_t>(cells_y_[k] - w) * width + (cells_x_[k] - w);
        for (int r = 0; r < side; ++r, row += width) {
          int32_t* out = sums + r * side;
          for (int q = 0; q < side; ++q) out[q] += ScoreValue(row[q]);
        }
      }
    } else {
      for (size_t k = 0; k < n; ++k) {
        for (int r = 0; r < side; ++r) {
          for (int q = 0; q < side; ++q) {
            sums[r * side + q] +=
                ScoreValue(grid.Value(Eigen::Array2i(cells_x_[k] - w + q, cells_y_[k] - w + r)));
          }
        }
      }
    }
    for (int r = 0; r < side; ++r) {
      for (int q = 0; q < side; ++q) {
        const double mean = MeanProbability(sums[r * side + q], n);
        const double score = mean * CandidateWeight(a, q - w, r - w, window, resolution);
        if (score > best.score) {
          best.score = score;
          best.mean_probability = mean;
          best.pose = Rigid2{initial_pose.x + (q - w) * resolution,
                             initial_pose.y + (r - w) * resolution, NormalizeAngle(theta)};
        }
      }
    }
  }
  best.num_candidates = (2 * window.num_angles_per_side + 1) * side * side;
  return best;
}

ScanMatchResult RealTimeCorrelativeScanMatcher::MatchExhaustive(const Rigid2& initial_pose,
                                                                const PointCloud& points,
                                                                const ProbabilityGrid& grid) const {
  SEEKMAP_CHECK(!points.empty());
  const SearchWindow window = ComputeSearchWindow(points, grid);
  const int w = window.linear_bound_cells;
  const double resolution = grid.resolution_m();
  ScanMatchResult best;
  best.score = -1.0;
  for (int a = -window.num_angles_per_side; a <= window.num_angles_per_side; ++a) {
    const double theta = initial_pose.theta + a * window.angular_step_rad;
    for (int j = -w; j <= w; ++j) {
      for (int i = -w; i <= w; ++i) {
        const Rigid2 candidate{initial_pose.x + i * resolution, initial_pose.y + j * resolution,
                               theta};
        const float c = static_cast<float>(std::cos(candidate.theta));
        const float s = static_cast<float>(std::sin(candidate.theta));
        int64_t sum = 0;
        for (const Eigen::Vector2f& p : points) {
          const Eigen::Vector2f world(static_cast<float>(candidate.x) + c * p.x() - s * p.y(),
                                      static_cast<float>(candidate.y) + s * p.x() + c * p.y());
          sum += ScoreValue(grid.Value(grid.CellIndex(world)));
        }
        const double mean = MeanProbability(sum, points.size());
        const double score = mean * CandidateWeight(a, i, j, window, resolution);
        if (score > best.score) {
          best.score = score;
          best.mean_probability = mean;
          best.pose = Rigid2{candidate.x, candidate.y, NormalizeAngle(theta)};
        }
      }
    }
  }
  best.num_candidates = (2 * window.num_angles_per_side + 1) * (2 * w + 1) * (2 * w + 1);
  return best;
}

}  // namespace seekmap::slam
