// The grid cues FindGridDoorways and FindWallGaps look along rows and
// columns only, but a SLAM map's axes are wherever the robot started: its
// walls may run at any angle. WallFrame estimates the dominant wall
// direction (the free/occupied boundary's gradient orientations folded
// modulo 90 degrees, a magnitude-weighted circular mean) and, when it is
// off the axes, holds the grid turned so that its walls are axis-aligned;
// cuts found there are mapped back to the map frame.
#ifndef SEEKMAP_CORE_NAVGRAPH_WALL_FRAME_H_
#define SEEKMAP_CORE_NAVGRAPH_WALL_FRAME_H_

#include <cmath>
#include <vector>

#include "Eigen/Core"
#include "core/navgraph/room_areas.h"

namespace seekmap::navgraph {

// The dominant wall direction, radians in (-pi/4, pi/4]; 0 when the grid
// has no boundary or no dominant direction (concentration below 0.2).
double DominantWallAngle(const FreeSpaceGrid& grid);

class WallFrame {
 public:
  // Default min_angle: 5 degrees. A grid whose walls are closer to the axes
  // is used as it is: drawn floor plans are not resampled, and the IPA maps
  // with walls at a few degrees (Freiburg101 -4.8, lab_ipa -3.0) score
  // slightly better unturned.
  static constexpr double kDefaultMinAngleRad = 5.0 * M_PI / 180.0;

  // Keeps a reference to `grid` (which must outlive this) when it is used
  // as it is.
  explicit WallFrame(const FreeSpaceGrid& grid, double min_angle_rad = kDefaultMinAngleRad);
  WallFrame(const WallFrame&) = delete;
  WallFrame& operator=(const WallFrame&) = delete;

  double angle_rad() const { return angle_; }
  bool rotated() const { return rotated_; }
  // The grid with axis-aligned walls (the input itself when not rotated):
  // turned by -angle about the input's centre, enlarged to hold all of it,
  // cells from outside the input occupied.
  const FreeSpaceGrid& grid() const { return rotated_ ? turned_ : original_; }
  // A point or cuts of grid() in the input grid's frame.
  Eigen::Vector2d ToMap(const Eigen::Vector2d& p) const;
  // A point of the input grid in grid()'s frame (the inverse of ToMap).
  Eigen::Vector2d ToFrame(const Eigen::Vector2d& p) const;
  std::vector<DoorCut> ToMap(std::vector<DoorCut> cuts) const;

 private:
  const FreeSpaceGrid& original_;
  double angle_ = 0.0;
  bool rotated_ = false;
  Eigen::Vector2d centre_ = Eigen::Vector2d::Zero();
  FreeSpaceGrid turned_;
};

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_WALL_FRAME_H_
