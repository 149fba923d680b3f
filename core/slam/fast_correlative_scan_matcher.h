#ifndef SEEKMAP_CORE_SLAM_FAST_CORRELATIVE_SCAN_MATCHER_H_
#define SEEKMAP_CORE_SLAM_FAST_CORRELATIVE_SCAN_MATCHER_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/common/rigid2.h"
#include "core/slam/probability_grid.h"
#include "core/slam/range_data.h"

namespace seekmap::slam {

struct FastCorrelativeScanMatcherOptions {
  // Precomputation depth: grids of cell blocks 1, 2, 4, ... 2^(depth-1)
  // (Cartographer 2D: 7).
  int branch_and_bound_depth = 7;
  // Linear search window, +- metres around the initial pose (loop closure
  // near the current estimate; Cartographer 2D constraint builder: 7 m).
  double linear_search_window_m = 7.0;
  // Angular search window, +- radians (Cartographer: 30 deg).
  double angular_search_window_rad = 30.0 * M_PI / 180.0;
  // The angular step moves a point at this range by one cell (Hess et al.
  // 2016, eq. (7), with the scan's farthest point capped here, as in the
  // real-time matcher): farther points may move by a little more per step,
  // which the continuous refinement after the search absorbs. Without the
  // cap fr-clinic's 50 m returns gave 3x more angles than intel's.
  double max_range_for_angular_step_m = 15.0;
  // Candidates scoring below this are not matches (mean cell probability).
  double min_score = 0.55;

  bool IsValid(std::string* error) const;
};

struct FastMatchResult {
  // Pose of the scan's frame in the grid's frame.
  Rigid2 pose;
  // Mean probability (0..1, quantised to 1/255) of the scan points.
  double score = 0.0;
};

// Branch-and-bound correlative scan matching of a scan against a finished
// submap's grid (Hess et al. 2016, Sec. V-B/C, Algorithm 3): exact search of
// the best discretised pose in a window, with precomputed max-over-block
// grids as the bounds. Build once per grid (costs O(cells * depth)), then
// Match any number of scans; Match is const and thread-safe.
class FastCorrelativeScanMatcher {
 public:
  FastCorrelativeScanMatcher(const ProbabilityGrid& grid,
                             const FastCorrelativeScanMatcherOptions& options);

  // Best pose within the window around `initial_pose` (scan -> grid frame)
  // for `points` (scan frame), or nullopt when none reaches min_score.
  std::optional<FastMatchResult> Match(const Rigid2& initial_pose, const PointCloud& points) const;

  // The best poses of distinct places: branch and bound that keeps the
  // `max_results` best leaves of which no two lie within `min_separation_m`
  // and `min_separation_rad` of each other (a leaf near a kept one replaces
  // it only if better), pruning by the worst kept. Best first; the first is
  // Match()'s result. For relocalisation among look-alike places.
  std::vector<FastMatchResult> MatchAll(const Rigid2& initial_pose, const PointCloud& points,
                                        int max_results, double min_separation_m,
                                        double min_separation_rad) const;

  // The same search without bounds: every discretised pose scored at full
  // resolution (the baseline for the benchmark; identical result).
  std::optional<FastMatchResult> MatchExhaustive(const Rigid2& initial_pose,
                                                 const PointCloud& points) const;

  // Bytes held by the precomputation grids.
  size_t MemoryBytes() const;

 private:
  // Max over a (2^k)-cell block starting at each cell; cells outside read 0.
  struct PrecomputationGrid {
    int offset_x = 0;  // cell (0,0) here is grid cell (-offset_x, -offset_y)
    int offset_y = 0;
    int width = 0;
    int height = 0;
    std::vector<uint8_t> cells;
    uint8_t Get(int x, int y) const {
      x += offset_x;
      y += offset_y;
      if (x < 0 || y < 0 || x >= width || y >= height) return 0;
      return cells[static_cast<size_t>(y) * width + x];
    }
  };
  struct Candidate {
    int scan_index;
    int x;
    int y;
    int score;  // sum of cell values
  };
  struct DiscreteScans {
    std::vector<double> angles;                      // offsets from the initial angle
    std::vector<std::vector<Eigen::Array2i>> cells;  // per angle, grid cells at zero offset
    int window_cells = 0;
  };

  DiscreteScans Discretize(const Rigid2& initial_pose, const PointCloud& points) const;
  int Score(const PrecomputationGrid& grid, const std::vector<Eigen::Array2i>& cells, int dx,
            int dy) const;
  // The children of `parent` (a block at `depth`) that lie in the window,
  // scored on the next finer grid, best first; returns how many (<= 4).
  int Children(const DiscreteScans& scans, int depth, const Candidate& parent,
               Candidate children[4]) const;
  void Search(const DiscreteScans& scans, int depth, const Candidate& parent, int min_score,
              Candidate* best) const;
  struct TopCandidates;
  void SearchAll(const DiscreteScans& scans, int depth, const Candidate& parent,
                 TopCandidates* top) const;
  int MinScoreSum(size_t num_points) const;
  FastMatchResult ToResult(const Rigid2& initial_pose, const DiscreteScans& scans,
                           const Candidate& c, size_t num_points) const;

  FastCorrelativeScanMatcherOptions options_;
  double resolution_m_;
  Eigen::Vector2d origin_;
  std::vector<PrecomputationGrid> grids_;  // index = depth (0 = full resolution)
};

}  // namespace seekmap::slam

#endif  // SEEKMAP_CORE_SLAM_FAST_CORRELATIVE_SCAN_MATCHER_H_
