#ifndef SEEKMAP_TOOLS_EVAL_SLAM_COMMAND_H_
#define SEEKMAP_TOOLS_EVAL_SLAM_COMMAND_H_

namespace seekmap::eval {

// seekmap-eval slam --log FILE --out POSES.txt [--skip-malformed]
// Runs graph SLAM over a CARMEN log as fast as it can and writes one line
// per laser scan: "timestamp x y theta" (timestamp verbatim from the log,
// optimised robot pose in metres and radians). See SlamUsage().
int RunSlam(int argc, char** argv);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_SLAM_COMMAND_H_
