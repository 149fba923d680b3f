#ifndef SEEKMAP_TOOLS_EVAL_SLAM_COMMAND_H_
#define SEEKMAP_TOOLS_EVAL_SLAM_COMMAND_H_

#include <string>
#include <vector>

#include "Eigen/Core"
#include "core/mapping/occupancy_grid.h"

namespace seekmap::eval {

// Writes the map in grey (free white, occupied black, unknown grey) with
// the contradicting endpoints (EvaluateConsistency) in red, north up, as
// an image (format by the extension); false when it cannot be written.
bool WriteConsistencyImage(const mapping::OccupancyGrid& grid,
                           const std::vector<Eigen::Vector2d>& contradictions,
                           const std::string& path);

// seekmap-eval slam --log FILE --out POSES.txt [--skip-malformed]
// Runs graph SLAM over a CARMEN log as fast as it can and writes one line
// per laser scan: "timestamp x y theta" (timestamp verbatim from the log,
// optimised robot pose in metres and radians). See SlamUsage().
int RunSlam(int argc, char** argv);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_SLAM_COMMAND_H_
