#ifndef SEEKMAP_CORE_SLAM_REAL_TIME_CORRELATIVE_SCAN_MATCHER_H_
#define SEEKMAP_CORE_SLAM_REAL_TIME_CORRELATIVE_SCAN_MATCHER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/rigid2.h"
#include "core/slam/probability_grid.h"
#include "core/slam/range_data.h"

namespace seekmap::slam {

struct RealTimeCorrelativeScanMatcherOptions {
  // Half-width of the square translational search window around the
  // initial pose (Cartographer: 0.1 m).
  double linear_search_window_m = 0.15;
  // Half-width of the angular search window (Cartographer: 20 deg). On
  // intel.clf 10 deg and 20 deg give identical trajectories; 15 deg keeps a
  // margin at 3/4 of the cost of 20.
  double angular_search_window_rad = 15.0 * M_PI / 180.0;
  // Angular step. 0 = automatic: Cartographer's choice, the angle that moves
  // the farthest point by one cell, acos(1 - r^2 / (2 d^2)), with d capped
  // at max_range_for_angular_step_m.
  double angular_search_step_rad = 0.0;
  double max_range_for_angular_step_m = 15.0;
  // Each candidate's mean probability is multiplied by
  // exp(-(translation_delta_cost_weight * |dt| / m +
  //       rotation_delta_cost_weight * |da| / rad)^2)
  // (Cartographer's RealTimeCorrelativeScanMatcher2D; a prior towards the
  // initial pose as in Olson 2009, Sec. III-B). Cartographer: 0.1 / 0.1;
  // 1 / 1 was better on intel.clf (with the refiner weights of 0.5).
  double translation_delta_cost_weight = 1.0;
  double rotation_delta_cost_weight = 1.0;

  bool IsValid(std::string* error) const;
};

struct ScanMatchResult {
  // Best candidate: maps the tracking frame into the grid frame.
  Rigid2 pose;
  // Its weighted score; the mean probability is in [kMinProbability,
  // kMaxProbability] before weighting.
  double score = 0.0;
  double mean_probability = 0.0;
  int num_candidates = 0;
};

// Real-time correlative scan matching (Olson 2009, "Real-time correlative
// scan matching", ICRA; Sec. III): scores every pose of a discrete window
// (angles x cells) by the mean grid probability at the scan points, and
// returns the best. Candidate (a, i, j) is
// (initial.x + i * r, initial.y + j * r, initial.theta + a * step) for grid
// resolution r and |i|, |j| <= ceil(linear window / r).
//
// Match() is the fast implementation: one rotated, discretized copy of the
// scan per angle (Olson Sec. III-C "computing the rotations once"), after
// which every translation is an integer offset; the offsets of one scan
// point form (2w+1) contiguous runs of cells, summed for all translations at
// once (vectorizable). MatchExhaustive() is the brute-force baseline: each
// candidate transforms each point and looks up its cell, same candidates and
// score (results equal up to float rounding at cell boundaries).
//
// Not thread-safe (scratch buffers); use one instance per thread.
class RealTimeCorrelativeScanMatcher {
 public:
  explicit RealTimeCorrelativeScanMatcher(const RealTimeCorrelativeScanMatcherOptions& options);

  // `points` in the tracking frame; must not be empty. `initial_pose` maps
  // the tracking frame into the grid frame.
  ScanMatchResult Match(const Rigid2& initial_pose, const PointCloud& points,
                        const ProbabilityGrid& grid);
  ScanMatchResult MatchExhaustive(const Rigid2& initial_pose, const PointCloud& points,
                                  const ProbabilityGrid& grid) const;

  // The discrete window used for `points` on `grid`.
  struct SearchWindow {
    int num_angles_per_side = 0;
    double angular_step_rad = 0.0;
    int linear_bound_cells = 0;
  };
  SearchWindow ComputeSearchWindow(const PointCloud& points, const ProbabilityGrid& grid) const;

 private:
  double CandidateWeight(int angle_index, int i, int j, const SearchWindow& window,
                         double resolution_m) const;

  // Sums of one angle over runs padded to kColumns cells, into padded_sums_.
  template <int kColumns>
  void AccumulateRuns(const uint16_t* data, int width, int side, int w, size_t n);

  RealTimeCorrelativeScanMatcherOptions options_;
  std::vector<int32_t> padded_sums_;
  std::vector<int> cells_x_;
  std::vector<int> cells_y_;
  std::vector<int32_t> sums_;
};

}  // namespace seekmap::slam

#endif  // SEEKMAP_CORE_SLAM_REAL_TIME_CORRELATIVE_SCAN_MATCHER_H_
