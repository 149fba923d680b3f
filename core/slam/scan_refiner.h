#ifndef SEEKMAP_CORE_SLAM_SCAN_REFINER_H_
#define SEEKMAP_CORE_SLAM_SCAN_REFINER_H_

#include <string>

#include "core/common/rigid2.h"
#include "core/slam/probability_grid.h"
#include "core/slam/range_data.h"

namespace seekmap::slam {

// Weights of the least-squares problem of Hess et al. 2016, Sec. IV-C,
// eq. (CS) plus Cartographer's CeresScanMatcher2D regularizers:
//   sum_k (w_o / sqrt(K) * (1 - M(T p_k)))^2
//   + (w_t * |t - t_prior|)^2 + (w_r * (theta - theta_prior))^2
// with M the bicubically interpolated grid probability.
struct ScanRefinerOptions {
  // w_o (Cartographer 2D: 1).
  double occupied_space_weight = 1.0;
  // w_t, per metre. Cartographer 2D uses 10 (and w_r 40); on intel.clf
  // (local_slam_dev, relations < 10 s apart) 0.5 / 0.5 gave 0.0169 m /
  // 0.243 deg against 0.0221 m / 0.285 deg for 10 / 40, and 0.57 m instead
  // of 1.32 m mean error over all relations (less drift).
  double translation_weight = 0.5;
  // w_r, per radian; see translation_weight.
  double rotation_weight = 0.5;
  // Levenberg-Marquardt iterations (Cartographer 2D: 20).
  int max_num_iterations = 20;
  // Stop when the step is below these.
  double translation_tolerance_m = 1e-4;
  double rotation_tolerance_rad = 1e-4;

  bool IsValid(std::string* error) const;
};

struct ScanRefinerSummary {
  int num_iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  // J^T J of the occupied-space term alone at the returned pose, ordered
  // (x, y, theta) of the pose in the grid frame: how well the grid pins
  // each direction down (near-singular along a featureless corridor).
  Eigen::Matrix3d occupied_space_hessian = Eigen::Matrix3d::Zero();
};

// Continuous refinement of a scan pose against a probability grid:
// Levenberg-Marquardt on the 3 pose parameters, hand-written with Eigen
// (the 3x3 normal equations). Stateless apart from options; thread-safe.
class ScanRefiner {
 public:
  explicit ScanRefiner(const ScanRefinerOptions& options);

  // `points` in the tracking frame; `initial_pose` maps it into the grid
  // frame and is the start; `prior` the regularization target. Returns the
  // refined pose (never worse in cost than `initial_pose`).
  Rigid2 Refine(const Rigid2& prior, const Rigid2& initial_pose, const PointCloud& points,
                const ProbabilityGrid& grid, ScanRefinerSummary* summary = nullptr) const;

 private:
  ScanRefinerOptions options_;
};

}  // namespace seekmap::slam

#endif  // SEEKMAP_CORE_SLAM_SCAN_REFINER_H_
