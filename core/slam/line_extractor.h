#ifndef SEEKMAP_CORE_SLAM_LINE_EXTRACTOR_H_
#define SEEKMAP_CORE_SLAM_LINE_EXTRACTOR_H_

#include <string>
#include <vector>

#include "Eigen/Core"
#include "core/common/rigid2.h"
#include "core/sensors/sensor_types.h"

namespace seekmap::slam {

struct LineExtractorOptions {
  // Readings outside [min_range_m, max_range_m] (and within
  // no_return_margin_m of the scan's max range) are not line points.
  double min_range_m = 0.05;
  double max_range_m = 30.0;
  double no_return_margin_m = 1.0;
  // Consecutive points farther apart than this (metres) start a new
  // cluster: lines never bridge depth jumps or dropped beams.
  double max_point_gap_m = 0.3;
  // Split a cluster at its farthest point from the chord when that point is
  // farther than this (metres).
  double split_distance_m = 0.04;
  // Keep lines with at least this many points and this length.
  int min_num_points = 6;
  double min_length_m = 0.3;
  // Merge neighbouring lines whose directions differ by less than this and
  // whose merged fit stays within split_distance_m.
  double merge_angle_rad = 5.0 * M_PI / 180.0;

  bool IsValid(std::string* error) const;
};

// A straight segment fitted to consecutive scan points, in the laser frame
// (metres).
struct LineSegment {
  // Endpoints: the first and last point of the segment projected onto the
  // fitted line, in beam order.
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  Eigen::Vector2d end = Eigen::Vector2d::Zero();
  // Root-mean-square orthogonal distance of the points to the line, metres.
  double rms_residual_m = 0.0;
  int num_points = 0;
  // Beam indices of the first and last point.
  int first_beam = 0;
  int last_beam = 0;

  double length() const { return (end - start).norm(); }
  // The segment in another frame (`transform` maps laser -> that frame).
  LineSegment Transformed(const Rigid2& transform) const;
};

// Split-and-merge line extraction (Pavlidis & Horowitz 1974; the variant
// compared by Nguyen et al., "A comparison of line extraction algorithms
// using 2D laser rangefinder for indoor mobile robotics", IROS 2005,
// Sec. III-A): points are grouped at depth jumps, each group is split
// recursively at the point farthest from its endpoint chord, segments are
// fitted by total least squares, and collinear neighbours are merged.
// Stateless; thread-safe. Aborts if !options.IsValid().
std::vector<LineSegment> ExtractLines(const sensors::LaserScan& scan,
                                      const LineExtractorOptions& options);
// The same on points already in beam order (laser frame); `beams` gives
// each point's beam index (may be empty: then 0, 1, ...).
std::vector<LineSegment> ExtractLines(const std::vector<Eigen::Vector2d>& points,
                                      const std::vector<int>& beams,
                                      const LineExtractorOptions& options);

}  // namespace seekmap::slam

#endif  // SEEKMAP_CORE_SLAM_LINE_EXTRACTOR_H_
