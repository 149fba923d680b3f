#include "core/slam/range_data.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "absl/strings/str_cat.h"

namespace seekmap::slam {
namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

}  // namespace

bool AdaptiveVoxelFilterOptions::IsValid(std::string* error) const {
  if (!(max_length_m > 0.0)) {
    return Fail(error, absl::StrCat("max_length_m must be > 0, got ", max_length_m));
  }
  if (min_num_points < 1) {
    return Fail(error, absl::StrCat("min_num_points must be >= 1, got ", min_num_points));
  }
  if (!(max_range_m > 0.0)) {
    return Fail(error, absl::StrCat("max_range_m must be > 0, got ", max_range_m));
  }
  return true;
}

bool RangeDataOptions::IsValid(std::string* error) const {
  if (!(min_range_m >= 0.0)) {
    return Fail(error, absl::StrCat("min_range_m must be >= 0, got ", min_range_m));
  }
  if (!(max_range_m > min_range_m)) {
    return Fail(error, absl::StrCat("max_range_m must be > min_range_m, got ", max_range_m));
  }
  if (!(no_return_margin_m >= 0.0)) {
    return Fail(error, absl::StrCat("no_return_margin_m must be >= 0, got ", no_return_margin_m));
  }
  if (!(missing_data_ray_length_m >= 0.0)) {
    return Fail(error, absl::StrCat("missing_data_ray_length_m must be >= 0, got ",
                                    missing_data_ray_length_m));
  }
  if (!(voxel_filter_size_m >= 0.0)) {
    return Fail(error, absl::StrCat("voxel_filter_size_m must be >= 0, got ", voxel_filter_size_m));
  }
  std::string sub;
  if (!adaptive_voxel_filter.IsValid(&sub)) {
    return Fail(error, absl::StrCat("adaptive_voxel_filter.", sub));
  }
  return true;
}

Rigid2 SensorToTracking(const sensors::LaserScan& scan) {
  if (!scan.has_poses) return Rigid2::Identity();
  const Rigid2 robot{scan.robot_pose.x, scan.robot_pose.y, scan.robot_pose.theta};
  const Rigid2 laser{scan.laser_pose.x, scan.laser_pose.y, scan.laser_pose.theta};
  return Between(robot, laser);
}

RangeData ToRangeData(const sensors::LaserScan& scan, const RangeDataOptions& options) {
  const Rigid2 sensor_to_tracking = SensorToTracking(scan);
  RangeData result;
  result.origin = sensor_to_tracking * Eigen::Vector2f(0.f, 0.f);
  result.returns.reserve(scan.ranges_m.size());
  const double no_return_m =
      scan.max_range_m > 0.0 ? scan.max_range_m - options.no_return_margin_m : INFINITY;
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r = scan.ranges_m[i];
    if (!std::isfinite(r) || r < options.min_range_m) continue;
    const double angle = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    const Eigen::Vector2f direction(static_cast<float>(std::cos(angle)),
                                    static_cast<float>(std::sin(angle)));
    if (r >= no_return_m || r > options.max_range_m) {
      if (options.missing_data_ray_length_m > 0.0) {
        result.misses.push_back(
            sensor_to_tracking *
            Eigen::Vector2f(static_cast<float>(options.missing_data_ray_length_m) * direction));
      }
      continue;
    }
    result.returns.push_back(sensor_to_tracking *
                             Eigen::Vector2f(static_cast<float>(r) * direction));
  }
  if (options.voxel_filter_size_m > 0.0) {
    result.returns = VoxelFilter(result.returns, options.voxel_filter_size_m);
    result.misses = VoxelFilter(result.misses, options.voxel_filter_size_m);
  }
  return result;
}

PointCloud VoxelFilter(const PointCloud& points, double size_m) {
  // Sort (voxel key, index) pairs and keep the lowest index of each key:
  // O(n log n), no hashing, order of the survivors preserved.
  const float inv = static_cast<float>(1.0 / size_m);
  std::vector<std::pair<uint64_t, uint32_t>> keys;
  keys.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const int64_t kx = static_cast<int64_t>(std::floor(points[i].x() * inv));
    const int64_t ky = static_cast<int64_t>(std::floor(points[i].y() * inv));
    const uint64_t key =
        (static_cast<uint64_t>(kx) << 32) ^ (static_cast<uint64_t>(ky) & 0xffffffffu);
    keys.emplace_back(key, static_cast<uint32_t>(i));
  }
  std::sort(keys.begin(), keys.end());
  std::vector<uint32_t> kept;
  kept.reserve(keys.size());
  for (size_t i = 0; i < keys.size(); ++i) {
    if (i == 0 || keys[i].first != keys[i - 1].first) kept.push_back(keys[i].second);
  }
  std::sort(kept.begin(), kept.end());
  PointCloud result;
  result.reserve(kept.size());
  for (uint32_t i : kept) result.push_back(points[i]);
  return result;
}

PointCloud AdaptiveVoxelFilter(const PointCloud& points,
                               const AdaptiveVoxelFilterOptions& options) {
  PointCloud cropped;
  cropped.reserve(points.size());
  const float max_range_sq = static_cast<float>(options.max_range_m * options.max_range_m);
  for (const Eigen::Vector2f& p : points) {
    if (p.squaredNorm() <= max_range_sq) cropped.push_back(p);
  }
  const size_t min_num_points = static_cast<size_t>(options.min_num_points);
  if (cropped.size() <= min_num_points) return cropped;
  PointCloud result = VoxelFilter(cropped, options.max_length_m);
  if (result.size() >= min_num_points) return result;
  // Binary search for the largest edge that still keeps min_num_points
  // (Cartographer's voxel_filter.cc, same tolerance of 10%).
  for (double high = options.max_length_m; high > 1e-2 * options.max_length_m; high /= 2.0) {
    const double low = high / 2.0;
    result = VoxelFilter(cropped, low);
    if (result.size() >= min_num_points) {
      double lo = low, hi = high;
      while (hi / lo > 1.1) {
        const double mid = 0.5 * (lo + hi);
        PointCloud candidate = VoxelFilter(cropped, mid);
        if (candidate.size() >= min_num_points) {
          lo = mid;
          result = std::move(candidate);
        } else {
          hi = mid;
        }
      }
      return result;
    }
  }
  return result;
}

PointCloud TransformPointCloud(const PointCloud& points, const Rigid2& transform) {
  PointCloud result;
  result.reserve(points.size());
  for (const Eigen::Vector2f& p : points) result.push_back(transform * p);
  return result;
}

RangeData TransformRangeData(const RangeData& range_data, const Rigid2& transform) {
  return RangeData{transform * range_data.origin,
                   TransformPointCloud(range_data.returns, transform),
                   TransformPointCloud(range_data.misses, transform)};
}

}  // namespace seekmap::slam
