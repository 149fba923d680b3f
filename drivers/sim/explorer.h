#ifndef SEEKMAP_DRIVERS_SIM_EXPLORER_H_
#define SEEKMAP_DRIVERS_SIM_EXPLORER_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "core/sensors/sensor_types.h"
#include "drivers/sim/world.h"

namespace seekmap::drivers::sim {

struct ExplorerOptions {
  // Footprint radius of the robot, metres (the simulator copies the robot's).
  // Default 0.25.
  double robot_radius_m = 0.25;
  // Extra clearance kept by planned paths, metres: the robot centre plans
  // only over cells with clearance >= robot_radius_m + safety_margin_m.
  // Default 0.07 (an 0.8 m doorway leaves 0.375 m either side).
  double safety_margin_m = 0.07;
  // Line-of-sight range used to plan viewpoints, to define the coverage
  // target and to credit observations, metres; at most the laser's max
  // range. Shorter than the laser's 8 m so that the robot enters rooms rather
  // than glancing into them through doorways (nearby, dense returns are also
  // what a SLAM front end wants). Default 2.0.
  double view_range_m = 2.0;
  // Candidate viewpoints: one reachable cell per square of this side,
  // metres. Default 0.4.
  double viewpoint_spacing_m = 0.4;
  // Path-following speeds. Defaults 0.4 m/s, 1.0 rad/s.
  double cruise_speed_mps = 0.4;
  double max_angular_speed_radps = 1.0;
  // Pure-pursuit look-ahead distance, metres. Default 0.35.
  double lookahead_m = 0.35;
  // A viewpoint is reached within this distance, metres. Default 0.15.
  double goal_tolerance_m = 0.15;
  // A goal not reached within 2 x (planned length / cruise speed) + this
  // many seconds is dropped. Default 30.
  double goal_timeout_slack_s = 30.0;
  // Rotation in place at each viewpoint, radians (the laser sees 180 deg, so
  // a bit more than pi sees all around). Default 3.6.
  double spin_rad = 3.6;
  // A viewpoint is skipped once this fraction of the cells it was chosen for
  // have been seen (on the way to it, from elsewhere). Default 0.9.
  double viewpoint_done_fraction = 0.9;

  // OK, or InvalidArgument naming the first bad field ("explorer.<field>").
  absl::Status Validate() const;
};

// Coverage-tour exploration of a KNOWN world: the behaviour of the
// simulated robot, not the map the system builds. It plans on the
// simulator's ground-truth World and follows the robot's TRUE pose; that is
// legitimate here because the explorer is the simulator's driver (a stand-in
// for whoever steers the real robot), and the system under test only ever
// sees the odometry and the scans.
//
// Plan (at construction): reachable space R = the 8-connected component of
// cells with clearance >= robot_radius_m + safety_margin_m around the start;
// candidate viewpoints = one cell of R per viewpoint_spacing_m square (the
// one with the largest clearance); each candidate's visible set = free cells
// hit by ray casting all around within view_range_m. The coverage target T is
// the union of the visible sets ("reachable free space": free cells in line
// of sight, within view_range_m, of some reachable position). A greedy set
// cover picks viewpoints until no candidate adds more than a handful of cells.
//
// Tour (Update): repeatedly the nearest remaining viewpoint by path length
// (Dijkstra over R with a cost for low clearance, so paths keep off walls),
// followed by pure pursuit (turning in place first when the heading error is
// large), then a spin of spin_rad. Viewpoints whose cells were already seen
// by the real scans (Observe) are skipped; unreachable viewpoints are
// dropped. A collision makes the robot reverse for 1 s and
// replan; the third on the way to one goal, or a timeout, drops the goal.
// finished() when no viewpoint remains.
//
// Coverage (Observe): a target cell counts as seen when a simulated beam
// (from the true laser pose) passed through it within view_range_m.
//
// Thread-safety: not thread-safe.
class Explorer {
 public:
  struct Command {
    double v_mps = 0.0;
    double omega_radps = 0.0;
  };

  // `world` must outlive the explorer; options must be valid (CHECKed).
  Explorer(const World* world, const ExplorerOptions& options, const sensors::Pose2& start);

  // Marks the target cells the scan's beams passed through as seen.
  // `laser_pose` is the TRUE laser pose in the world frame.
  void Observe(const sensors::Pose2& laser_pose, const sensors::LaserScan& scan);

  // The velocity command for the robot at `true_pose`; `time_s` is the
  // simulated time (monotonic); `collided` reports that the last motion step
  // was blocked. Returns zero velocities once finished().
  Command Update(const sensors::Pose2& true_pose, double time_s, bool collided);

  bool finished() const { return finished_; }
  // Seen target cells / target cells, in [0, 1] (1 for an empty target).
  double coverage() const;
  int target_cells() const { return target_count_; }
  int seen_target_cells() const { return seen_target_count_; }
  // Free cells 8-connected (through free cells) to R, for comparison with
  // the visibility-based target.
  int connected_free_cells() const { return connected_free_count_; }
  int reachable_cells() const { return reachable_count_; }
  int viewpoints_planned() const { return static_cast<int>(viewpoints_.size()); }
  int viewpoints_visited() const { return visited_count_; }
  int viewpoints_skipped() const { return skipped_count_; }
  int goals_dropped() const { return dropped_count_; }

  // A default start: among cells with clearance >= clearance_m, the
  // largest 8-connected component's cell closest to the map centre (ties:
  // lowest index), heading 0. nullopt when there is no such cell.
  static std::optional<sensors::Pose2> DefaultStartPose(const World& world, double clearance_m);

  // Whether a path exists over cells with clearance >= clearance_m between
  // the cells containing a and b (8-connected).
  static bool PathExists(const World& world, double clearance_m, double ax_m, double ay_m,
                         double bx_m, double by_m);

 private:
  enum class Mode { kSelect, kDrive, kSpin, kRecover, kDone };
  struct Viewpoint {
    int cell = 0;
    std::vector<int> cells;  // target cells this viewpoint was chosen for
    int seen = 0;            // how many of `cells` are seen
    int failures = 0;
    bool done = false;
  };
  struct Point {
    double x, y;
  };

  void Plan(int start_cell);
  bool ViewpointSatisfied(const Viewpoint& v) const;
  // Nearest remaining viewpoint from `cell`, with its path; false if none.
  bool SelectGoal(const sensors::Pose2& pose, double time_s);
  int NearestReachableCell(int cx, int cy) const;
  Command Follow(const sensors::Pose2& pose);

  const World* world_;
  ExplorerOptions options_;
  std::vector<uint8_t> reachable_;  // per cell: in R
  std::vector<uint8_t> target_;     // per cell: in T
  std::vector<uint8_t> seen_;       // per cell: passed by a beam
  std::vector<int> owner_;          // per cell: viewpoint index or -1
  std::vector<int> viewpoint_at_;   // per cell: viewpoint located there or -1
  int target_count_ = 0;
  int seen_target_count_ = 0;
  int connected_free_count_ = 0;
  int reachable_count_ = 0;
  std::vector<Viewpoint> viewpoints_;

  Mode mode_ = Mode::kSelect;
  bool finished_ = false;
  int goal_ = -1;
  std::vector<Point> path_;
  size_t path_index_ = 0;
  double goal_deadline_s_ = 0.0;
  double spun_rad_ = 0.0;
  double recover_until_s_ = 0.0;
  double last_theta_ = 0.0;
  int visited_count_ = 0;
  int skipped_count_ = 0;
  int dropped_count_ = 0;
};

}  // namespace seekmap::drivers::sim

#endif  // SEEKMAP_DRIVERS_SIM_EXPLORER_H_
