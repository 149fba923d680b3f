#include "core/slam/fast_correlative_scan_matcher.h"

#include <algorithm>
#include <cmath>
#include <deque>

namespace seekmap::slam {
namespace {

// Probability [kMinProbability, kMaxProbability] <-> [0, 255].
uint8_t ToCellValue(float probability) {
  const float v = (probability - kMinProbability) / (kMaxProbability - kMinProbability) * 255.f;
  return static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}
double ToProbability(double mean_cell_value) {
  return kMinProbability + mean_cell_value / 255.0 * (kMaxProbability - kMinProbability);
}

// out[i] = max(in[i .. i + w - 1]) over a line that is padded with w - 1
// zeros on the left (so out has in.size() + w - 1 entries and out[i]
// covers in[i - (w - 1) .. i]); monotonic deque, O(n).
void SlidingMax(const uint8_t* in, int n, int stride, int w, uint8_t* out, int out_stride) {
  std::deque<int> window;  // indices into `in`, values decreasing
  for (int i = 0; i < n + w - 1; ++i) {
    if (i < n) {
      while (!window.empty() && in[window.back() * stride] <= in[i * stride]) window.pop_back();
      window.push_back(i);
    }
    while (!window.empty() && window.front() < i - (w - 1)) window.pop_front();
    out[i * out_stride] = window.empty() ? 0 : in[window.front() * stride];
  }
}

}  // namespace

bool FastCorrelativeScanMatcherOptions::IsValid(std::string* error) const {
  if (branch_and_bound_depth < 1 || branch_and_bound_depth > 12) {
    *error = "branch_and_bound_depth: must be in 1..12";
    return false;
  }
  if (!(linear_search_window_m >= 0.0)) {
    *error = "linear_search_window_m: must be >= 0";
    return false;
  }
  if (!(angular_search_window_rad >= 0.0 && angular_search_window_rad <= M_PI)) {
    *error = "angular_search_window_rad: must be in [0, pi]";
    return false;
  }
  if (!(max_range_for_angular_step_m > 0.0)) {
    *error = "max_range_for_angular_step_m: must be > 0";
    return false;
  }
  if (!(min_score >= kMinProbability && min_score <= kMaxProbability)) {
    *error = "min_score: must be in [0.1, 0.9]";
    return false;
  }
  return true;
}

FastCorrelativeScanMatcher::FastCorrelativeScanMatcher(
    const ProbabilityGrid& grid, const FastCorrelativeScanMatcherOptions& options)
    : options_(options), resolution_m_(grid.resolution_m()), origin_(grid.origin()) {
  const int width = grid.width();
  const int height = grid.height();
  std::vector<uint8_t> base(static_cast<size_t>(width) * height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      base[static_cast<size_t>(y) * width + x] = ToCellValue(grid.GetProbability({x, y}));
    }
  }
  grids_.resize(options_.branch_and_bound_depth);
  for (int depth = 0; depth < options_.branch_and_bound_depth; ++depth) {
    const int w = 1 << depth;
    PrecomputationGrid& g = grids_[depth];
    // Candidate offsets may put a block's corner up to w - 1 cells before
    // the grid: cell x here covers grid cells x - (w - 1) .. x... shifted so
    // that Get(x, y) = max over grid cells [x, x + w) x [y, y + w).
    g.offset_x = w - 1;
    g.offset_y = w - 1;
    g.width = width + w - 1;
    g.height = height + w - 1;
    std::vector<uint8_t> rows(static_cast<size_t>(g.width) * height);
    for (int y = 0; y < height; ++y) {
      SlidingMax(&base[static_cast<size_t>(y) * width], width, 1, w,
                 &rows[static_cast<size_t>(y) * g.width], 1);
    }
    g.cells.assign(static_cast<size_t>(g.width) * g.height, 0);
    for (int x = 0; x < g.width; ++x) {
      SlidingMax(&rows[x], height, g.width, w, &g.cells[x], g.width);
    }
    // SlidingMax's out[i] covers in[i - (w - 1) .. i]; with the offset of
    // w - 1, Get(x) reads out[x + w - 1] = max in[x .. x + w - 1]. Good.
  }
}

size_t FastCorrelativeScanMatcher::MemoryBytes() const {
  size_t bytes = 0;
  for (const PrecomputationGrid& g : grids_) bytes += g.cells.capacity();
  return bytes;
}

FastCorrelativeScanMatcher::DiscreteScans FastCorrelativeScanMatcher::Discretize(
    const Rigid2& initial_pose, const PointCloud& points) const {
  DiscreteScans scans;
  float max_range = 0.f;
  for (const auto& p : points) max_range = std::max(max_range, p.norm());
  max_range = std::min(max_range, static_cast<float>(options_.max_range_for_angular_step_m));
  const double r = resolution_m_;
  // Angular step so that the farthest point moves by about one cell
  // (Hess et al. 2016, eq. (7)).
  double step = max_range > r ? std::acos(1.0 - r * r / (2.0 * max_range * max_range)) : 0.1;
  step = std::max(step, 1e-4);
  const int num = static_cast<int>(std::ceil(options_.angular_search_window_rad / step));
  scans.window_cells = static_cast<int>(std::ceil(options_.linear_search_window_m / r));
  for (int k = -num; k <= num; ++k) {
    const double angle = k * step;
    const Rigid2 pose{initial_pose.x, initial_pose.y, initial_pose.theta + angle};
    std::vector<Eigen::Array2i> cells;
    cells.reserve(points.size());
    for (const auto& p : points) {
      const Eigen::Vector2d q = pose * Eigen::Vector2d(p.cast<double>());
      cells.emplace_back(static_cast<int>(std::floor((q.x() - origin_.x()) / r)),
                         static_cast<int>(std::floor((q.y() - origin_.y()) / r)));
    }
    scans.angles.push_back(angle);
    scans.cells.push_back(std::move(cells));
  }
  return scans;
}

int FastCorrelativeScanMatcher::Score(const PrecomputationGrid& grid,
                                      const std::vector<Eigen::Array2i>& cells, int dx,
                                      int dy) const {
  int sum = 0;
  for (const auto& c : cells) sum += grid.Get(c.x() + dx, c.y() + dy);
  return sum;
}

int FastCorrelativeScanMatcher::Children(const DiscreteScans& scans, int depth,
                                         const Candidate& parent, Candidate children[4]) const {
  // The four blocks of half the parent's edge, inside the window.
  const int half = 1 << (depth - 1);
  const PrecomputationGrid& grid = grids_[depth - 1];
  int n = 0;
  for (int ox : {0, half}) {
    for (int oy : {0, half}) {
      const int x = parent.x + ox;
      const int y = parent.y + oy;
      if (x > scans.window_cells || y > scans.window_cells) continue;
      children[n++] = {parent.scan_index, x, y, Score(grid, scans.cells[parent.scan_index], x, y)};
    }
  }
  // Insertion sort, best first (n <= 4; std::sort trips GCC 12's
  // -Warray-bounds on a 4-element array).
  for (int i = 1; i < n; ++i) {
    for (int j = i; j > 0 && children[j].score > children[j - 1].score; --j) {
      std::swap(children[j], children[j - 1]);
    }
  }
  return n;
}

void FastCorrelativeScanMatcher::Search(const DiscreteScans& scans, int depth,
                                        const Candidate& parent, int min_score,
                                        Candidate* best) const {
  Candidate children[4];
  const int n = Children(scans, depth, parent, children);
  for (int i = 0; i < n; ++i) {
    const Candidate& c = children[i];
    // Bounds: a child can beat `best` only if its upper bound does.
    if (c.score < min_score || c.score <= best->score) break;
    if (depth - 1 == 0) {
      *best = c;
    } else {
      Search(scans, depth - 1, c, min_score, best);
    }
  }
}

// The best leaves of distinct places found so far (see MatchAll).
struct FastCorrelativeScanMatcher::TopCandidates {
  int max_results;
  int separation_cells;
  int separation_angles;  // in angular steps
  int min_score;
  std::vector<Candidate> kept;  // unordered

  // Scores at or below this cannot enter.
  int Threshold() const {
    if (static_cast<int>(kept.size()) < max_results) return min_score - 1;
    int worst = kept.front().score;
    for (const Candidate& c : kept) worst = std::min(worst, c.score);
    return worst;
  }
  void Offer(const Candidate& c) {
    for (Candidate& k : kept) {
      if (std::abs(k.x - c.x) <= separation_cells && std::abs(k.y - c.y) <= separation_cells &&
          std::abs(k.scan_index - c.scan_index) <= separation_angles) {
        if (c.score > k.score) k = c;
        return;
      }
    }
    kept.push_back(c);
    if (static_cast<int>(kept.size()) > max_results) {
      auto worst = std::min_element(
          kept.begin(), kept.end(),
          [](const Candidate& a, const Candidate& b) { return a.score < b.score; });
      kept.erase(worst);
    }
  }
};

void FastCorrelativeScanMatcher::SearchAll(const DiscreteScans& scans, int depth,
                                           const Candidate& parent, TopCandidates* top) const {
  Candidate children[4];
  const int n = Children(scans, depth, parent, children);
  for (int i = 0; i < n; ++i) {
    const Candidate& c = children[i];
    if (c.score <= top->Threshold()) break;
    if (depth - 1 == 0) {
      top->Offer(c);
    } else {
      SearchAll(scans, depth - 1, c, top);
    }
  }
}

int FastCorrelativeScanMatcher::MinScoreSum(size_t num_points) const {
  return static_cast<int>(std::ceil((options_.min_score - kMinProbability) /
                                    (kMaxProbability - kMinProbability) * 255.0 *
                                    static_cast<double>(num_points)));
}

std::vector<FastMatchResult> FastCorrelativeScanMatcher::MatchAll(const Rigid2& initial_pose,
                                                                  const PointCloud& points,
                                                                  int max_results,
                                                                  double min_separation_m,
                                                                  double min_separation_rad) const {
  std::vector<FastMatchResult> results;
  if (points.empty() || max_results < 1) return results;
  const DiscreteScans scans = Discretize(initial_pose, points);
  const int top_depth = options_.branch_and_bound_depth - 1;
  const int w = 1 << top_depth;
  const double step =
      scans.angles.size() > 1 ? std::abs(scans.angles[1] - scans.angles[0]) : 2.0 * M_PI;
  TopCandidates top{max_results,
                    static_cast<int>(std::floor(min_separation_m / resolution_m_)),
                    static_cast<int>(std::floor(min_separation_rad / step)),
                    MinScoreSum(points.size()),
                    {}};
  std::vector<Candidate> candidates;
  for (int s = 0; s < static_cast<int>(scans.angles.size()); ++s) {
    for (int x = -scans.window_cells; x <= scans.window_cells; x += w) {
      for (int y = -scans.window_cells; y <= scans.window_cells; y += w) {
        candidates.push_back({s, x, y, Score(grids_[top_depth], scans.cells[s], x, y)});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  for (const Candidate& c : candidates) {
    if (c.score <= top.Threshold()) break;
    if (top_depth == 0) {
      top.Offer(c);
    } else {
      SearchAll(scans, top_depth, c, &top);
    }
  }
  std::sort(top.kept.begin(), top.kept.end(),
            [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  for (const Candidate& c : top.kept)
    results.push_back(ToResult(initial_pose, scans, c, points.size()));
  return results;
}

FastMatchResult FastCorrelativeScanMatcher::ToResult(const Rigid2& initial_pose,
                                                     const DiscreteScans& scans, const Candidate& c,
                                                     size_t num_points) const {
  FastMatchResult result;
  result.pose = Rigid2{initial_pose.x + c.x * resolution_m_, initial_pose.y + c.y * resolution_m_,
                       NormalizeAngle(initial_pose.theta + scans.angles[c.scan_index])};
  result.score = ToProbability(static_cast<double>(c.score) / static_cast<double>(num_points));
  return result;
}

std::optional<FastMatchResult> FastCorrelativeScanMatcher::Match(const Rigid2& initial_pose,
                                                                 const PointCloud& points) const {
  if (points.empty()) return std::nullopt;
  const DiscreteScans scans = Discretize(initial_pose, points);
  const int top = options_.branch_and_bound_depth - 1;
  const int w = 1 << top;
  const int min_score = static_cast<int>(std::ceil((options_.min_score - kMinProbability) /
                                                   (kMaxProbability - kMinProbability) * 255.0 *
                                                   static_cast<double>(points.size())));
  std::vector<Candidate> candidates;
  for (int s = 0; s < static_cast<int>(scans.angles.size()); ++s) {
    for (int x = -scans.window_cells; x <= scans.window_cells; x += w) {
      for (int y = -scans.window_cells; y <= scans.window_cells; y += w) {
        candidates.push_back({s, x, y, Score(grids_[top], scans.cells[s], x, y)});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  Candidate best{-1, 0, 0, min_score - 1};
  for (const Candidate& c : candidates) {
    if (c.score < min_score || c.score <= best.score) break;
    if (top == 0) {
      best = c;
    } else {
      Search(scans, top, c, min_score, &best);
    }
  }
  if (best.scan_index < 0) return std::nullopt;
  return ToResult(initial_pose, scans, best, points.size());
}

std::optional<FastMatchResult> FastCorrelativeScanMatcher::MatchExhaustive(
    const Rigid2& initial_pose, const PointCloud& points) const {
  if (points.empty()) return std::nullopt;
  const DiscreteScans scans = Discretize(initial_pose, points);
  const int min_score = static_cast<int>(std::ceil((options_.min_score - kMinProbability) /
                                                   (kMaxProbability - kMinProbability) * 255.0 *
                                                   static_cast<double>(points.size())));
  Candidate best{-1, 0, 0, min_score - 1};
  for (int s = 0; s < static_cast<int>(scans.angles.size()); ++s) {
    for (int x = -scans.window_cells; x <= scans.window_cells; ++x) {
      for (int y = -scans.window_cells; y <= scans.window_cells; ++y) {
        const int score = Score(grids_[0], scans.cells[s], x, y);
        if (score > best.score) best = {s, x, y, score};
      }
    }
  }
  if (best.scan_index < 0) return std::nullopt;
  return ToResult(initial_pose, scans, best, points.size());
}

}  // namespace seekmap::slam
