#include "core/navgraph/wall_frame.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "opencv2/core.hpp"
#include "opencv2/imgproc.hpp"

namespace seekmap::navgraph {
namespace {

Eigen::Vector2d Rotate(const Eigen::Vector2d& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

}  // namespace

double DominantWallAngle(const FreeSpaceGrid& grid) {
  if (grid.width < 3 || grid.height < 3) return 0.0;
  // Gradient of the smoothed free mask (row = cell y): smoothing first
  // removes most of the pull of a rasterised edge's stairs towards the axes.
  cv::Mat mask(grid.height, grid.width, CV_32F);
  for (int y = 0; y < grid.height; ++y) {
    float* row = mask.ptr<float>(y);
    for (int x = 0; x < grid.width; ++x) row[x] = grid.free[y * grid.width + x] != 0 ? 1.f : 0.f;
  }
  cv::GaussianBlur(mask, mask, cv::Size(0, 0), 2.0, 2.0, cv::BORDER_REPLICATE);
  cv::Mat gx, gy;
  cv::Sobel(mask, gx, CV_32F, 1, 0, 3);
  cv::Sobel(mask, gy, CV_32F, 0, 1, 3);
  double sum_c = 0, sum_s = 0, sum_w = 0;
  for (int y = 0; y < grid.height; ++y) {
    const float* px = gx.ptr<float>(y);
    const float* py = gy.ptr<float>(y);
    for (int x = 0; x < grid.width; ++x) {
      const double w = std::hypot(px[x], py[x]);
      if (w < 1e-3) continue;
      const double a = 4.0 * std::atan2(py[x], px[x]);
      sum_c += w * std::cos(a);
      sum_s += w * std::sin(a);
      sum_w += w;
    }
  }
  if (sum_w <= 0 || std::hypot(sum_c, sum_s) < 0.2 * sum_w) return 0.0;
  double angle = std::atan2(sum_s, sum_c) / 4.0;  // (-pi/4, pi/4]
  if (angle <= -M_PI / 4) angle += M_PI / 2;
  return angle;
}

WallFrame::WallFrame(const FreeSpaceGrid& grid, double min_angle_rad)
    : original_(grid), angle_(DominantWallAngle(grid)) {
  if (std::abs(angle_) < min_angle_rad || grid.width <= 0 || grid.height <= 0) return;
  rotated_ = true;
  const double res = grid.resolution_m;
  centre_ = {grid.origin_x_m + 0.5 * grid.width * res, grid.origin_y_m + 0.5 * grid.height * res};
  // Bounding box of the input's corners turned by -angle.
  double lo_x = std::numeric_limits<double>::max(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d corner(grid.origin_x_m + ((i & 1) ? grid.width * res : 0.0),
                                 grid.origin_y_m + ((i & 2) ? grid.height * res : 0.0));
    const Eigen::Vector2d q = centre_ + Rotate(corner - centre_, -angle_);
    lo_x = std::min(lo_x, q.x());
    lo_y = std::min(lo_y, q.y());
    hi_x = std::max(hi_x, q.x());
    hi_y = std::max(hi_y, q.y());
  }
  turned_.resolution_m = res;
  turned_.origin_x_m = lo_x;
  turned_.origin_y_m = lo_y;
  turned_.width = static_cast<int>(std::ceil((hi_x - lo_x) / res));
  turned_.height = static_cast<int>(std::ceil((hi_y - lo_y) / res));
  turned_.free.assign(static_cast<size_t>(turned_.width) * turned_.height, 0);
  // Nearest neighbour: each turned cell's centre taken back to the input.
  for (int cy = 0; cy < turned_.height; ++cy) {
    for (int cx = 0; cx < turned_.width; ++cx) {
      const Eigen::Vector2d p = ToMap(turned_.CellCentre(cx, cy));
      if (grid.IsFree(grid.CellX(p.x()), grid.CellY(p.y()))) {
        turned_.free[static_cast<size_t>(cy) * turned_.width + cx] = 1;
      }
    }
  }
}

Eigen::Vector2d WallFrame::ToMap(const Eigen::Vector2d& p) const {
  return rotated_ ? Eigen::Vector2d(centre_ + Rotate(p - centre_, angle_)) : p;
}

Eigen::Vector2d WallFrame::ToFrame(const Eigen::Vector2d& p) const {
  return rotated_ ? Eigen::Vector2d(centre_ + Rotate(p - centre_, -angle_)) : p;
}

std::vector<DoorCut> WallFrame::ToMap(std::vector<DoorCut> cuts) const {
  if (!rotated_) return cuts;
  for (DoorCut& c : cuts) {
    c.a = ToMap(c.a);
    c.b = ToMap(c.b);
  }
  return cuts;
}

}  // namespace seekmap::navgraph
