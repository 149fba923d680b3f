// Door detection while moving: a door is hypothesised where the robot passes
// a short, narrow opening, measured across its heading in the laser scan.
//
// MeasureOpening (one scan): among the returns whose position along the
// laser's x axis is within jamb_window_m of the laser (and nearer than
// max_door_width_m), the closest pair of a left (y > 0) and a right (y < 0)
// one such that the laser lies between them (projects inside the segment,
// at most jamb_window_m off it); width = their distance, so it does not
// depend on the angle at which the robot crosses. No such pair = no
// opening.
//
// DoorDetector (a scan stream): a "passage" starts when the width falls in
// [min_door_width_m, max_door_width_m] and ends when it leaves that range.
// The passage is a door when it was short (the robot travelled at most
// max_passage_length_m inside it: a door frame, not a corridor) and the
// robot crossed the line between the jambs of the narrowest scan by at least
// min_crossing_m (it went through, not in and back). After a passage that
// was too long, a new one starts only once the opening widened again.
// Scans taken after less than min_step_m of laser motion (turning on the
// spot) are ignored: "across the heading" needs the robot to drive.
#ifndef SEEKMAP_CORE_NAVGRAPH_DOOR_DETECTOR_H_
#define SEEKMAP_CORE_NAVGRAPH_DOOR_DETECTOR_H_

#include <optional>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "core/common/rigid2.h"
#include "core/navgraph/nav_graph.h"
#include "core/sensors/sensor_types.h"

namespace seekmap::navgraph {

struct DoorDetectorOptions {
  // Free width range of a door, metres. Defaults 0.55 and 1.3 (doorways are
  // 0.7-1.2 m; the simulated robot needs 0.64 m to pass).
  double min_door_width_m = 0.55;
  double max_door_width_m = 1.3;
  // Half-length along the heading of the band in which jamb returns are
  // taken, metres. Default 0.3.
  double jamb_window_m = 0.3;
  // Longest narrow stretch that is still a door, metres. Default 1.2.
  double max_passage_length_m = 1.2;
  // Minimum net displacement across the jamb line, metres. Default 0.2.
  double min_crossing_m = 0.2;
  // Scans after less laser motion than this are ignored, metres. Default 0.02.
  double min_step_m = 0.02;

  // OK, or InvalidArgument naming the field ("door.<field>").
  absl::Status Validate() const;
};

// Jamb points in the laser frame (x forward, y left), metres.
struct Opening {
  double width_m = 0.0;
  Eigen::Vector2d left = Eigen::Vector2d::Zero();
  Eigen::Vector2d right = Eigen::Vector2d::Zero();
};
std::optional<Opening> MeasureOpening(const sensors::LaserScan& scan,
                                      const DoorDetectorOptions& options);

struct DoorObservation {
  Eigen::Vector2d centre;  // map frame
  DoorGeometry jambs;      // map frame
  // Unit normal of the jamb line pointing the way the robot went through.
  Eigen::Vector2d direction;
};

// Thread-compatible; one per scan stream.
class DoorDetector {
 public:
  explicit DoorDetector(const DoorDetectorOptions& options) : options_(options) {}

  // `laser_pose` = the laser's pose in the map frame when `scan` was taken.
  // Returns a door when this scan ended a passage that qualifies.
  std::optional<DoorObservation> AddScan(const Rigid2& laser_pose, const sensors::LaserScan& scan);
  // The robot is inside a narrow passage that may still turn out a door.
  bool in_passage() const { return in_passage_; }

 private:
  DoorDetectorOptions options_;
  bool have_last_ = false;
  Eigen::Vector2d last_position_ = Eigen::Vector2d::Zero();
  bool in_passage_ = false;
  bool wait_for_wide_ = false;
  double passage_length_m_ = 0.0;
  Eigen::Vector2d passage_start_ = Eigen::Vector2d::Zero();
  double best_width_m_ = 0.0;
  Eigen::Vector2d best_left_ = Eigen::Vector2d::Zero();  // map frame
  Eigen::Vector2d best_right_ = Eigen::Vector2d::Zero();
};

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_DOOR_DETECTOR_H_
