#ifndef SEEKMAP_CORE_SLAM_RANGE_DATA_H_
#define SEEKMAP_CORE_SLAM_RANGE_DATA_H_

#include <string>
#include <vector>

#include "Eigen/Core"
#include "core/common/rigid2.h"
#include "core/sensors/sensor_types.h"

namespace seekmap::slam {

using PointCloud = std::vector<Eigen::Vector2f>;

// One laser scan as points (metres) in some frame, Cartographer-style
// (Hess et al. 2016, Sec. IV-A): `origin` is where the rays start, `returns`
// are hits (the beam ended on an obstacle) and `misses` are the ends of
// rays that saw only free space (no return, or a reading beyond the usable
// range, shortened to a fixed length).
struct RangeData {
  Eigen::Vector2f origin = Eigen::Vector2f::Zero();
  PointCloud returns;
  PointCloud misses;
};

// Cartographer's AdaptiveVoxelFilter: thins a point cloud with the largest
// voxel edge <= max_length_m that keeps at least min_num_points points.
struct AdaptiveVoxelFilterOptions {
  // Upper bound on the voxel edge length.
  double max_length_m = 0.5;
  // Clouds with at most this many points are returned unchanged.
  int min_num_points = 200;
  // Points farther than this from the frame origin are dropped first.
  double max_range_m = 50.0;

  bool IsValid(std::string* error) const;
};

struct RangeDataOptions {
  // Readings below this are dropped (sensor self-hits, zeros).
  double min_range_m = 0.05;
  // Usable range: readings beyond it become misses. 30 m keeps almost all
  // of Intel's real returns while dropping the long grazing ones.
  double max_range_m = 30.0;
  // Readings within this margin of the scan's max_range_m are "no return"
  // (logs clip no-return to e.g. 81.83 for a stated 81.9).
  double no_return_margin_m = 1.0;
  // Length of the free-space ray inserted for a no-return / beyond-range
  // beam; 0 drops such beams.
  double missing_data_ray_length_m = 5.0;
  // Voxel filter (keep one point per voxel) applied to returns and misses
  // of the range data inserted into submaps; 0 disables.
  double voxel_filter_size_m = 0.025;
  // The sparser cloud used for scan matching.
  AdaptiveVoxelFilterOptions adaptive_voxel_filter;

  bool IsValid(std::string* error) const;
};

// The laser's mounting on the robot (sensor -> tracking frame). For scans
// that carry both poses in odometry (FLASER, ROBOTLASER) it is
// inv(robot_pose) * laser_pose; otherwise identity.
Rigid2 SensorToTracking(const sensors::LaserScan& scan);

// Converts `scan` into range data in the tracking (robot) frame, voxel
// filtered with options.voxel_filter_size_m. Beams with non-finite or
// too-short readings are dropped.
RangeData ToRangeData(const sensors::LaserScan& scan, const RangeDataOptions& options);

// Keeps the first point of each square voxel of edge `size_m` (order kept).
PointCloud VoxelFilter(const PointCloud& points, double size_m);

// See AdaptiveVoxelFilterOptions.
PointCloud AdaptiveVoxelFilter(const PointCloud& points, const AdaptiveVoxelFilterOptions& options);

RangeData TransformRangeData(const RangeData& range_data, const Rigid2& transform);
PointCloud TransformPointCloud(const PointCloud& points, const Rigid2& transform);

}  // namespace seekmap::slam

#endif  // SEEKMAP_CORE_SLAM_RANGE_DATA_H_
