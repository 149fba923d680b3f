// Builds the navigation graph incrementally from the robot's pose stream
// (and, optionally, its laser scans), after the seed's method:
//   * a new waypoint node when the robot is farther than node_spacing_m
//     from every node it can reach (see below); never within
//     min_node_spacing_m of a node it cannot rule out;
//   * the robot's "current node" is the nearest reachable node (with
//     switch_hysteresis_m); an edge each time it changes, i.e. whenever the
//     robot moves from the region of one node to another;
//   * door nodes where the DoorDetector sees the robot pass a short narrow
//     opening (a door within door_merge_distance_m of an earlier one is the
//     same door; earlier edges whose straight segment crosses a new door's
//     jamb line are re-routed through it), so that the robot's moves through a door are
//     waypoint - door - waypoint; crossing a known door's jamb line (extended
//     by door_crossing_extension_m) is passing it even when the detector
//     misses the passage this time;
//   * after each new edge, doors that no longer separate rooms are refuted
//     (DropFalseDoors): the robot connected two nodes of "different rooms"
//     without passing the door between them.
// A node is reachable when the segment robot -> node crosses no door (the
// jamb line extended by door_crossing_extension_m) and, with a scan, the
// beam towards it is not blocked (a node behind the robot's 180 degree field
// of view counts as unknown: usable only closer than min_node_spacing_m;
// without a scan every node counts as visible); with opening_check, a
// visible node farther than min_node_spacing_m whose line of sight passes
// an opening of door width is not moved to (NavGraphOptions).
// Node spacing default 2.0 m: a few nodes per room, and rooms of 2 x 2 m
// still get their own node.
//
// Thread-compatible: owned and driven by one thread (the mapping loop).
#ifndef SEEKMAP_CORE_NAVGRAPH_NAV_GRAPH_BUILDER_H_
#define SEEKMAP_CORE_NAVGRAPH_NAV_GRAPH_BUILDER_H_

#include <algorithm>
#include <deque>
#include <limits>
#include <string>
#include <string_view>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/common/rigid2.h"
#include "core/navgraph/door_detector.h"
#include "core/navgraph/nav_graph.h"
#include "core/navgraph/room_partition.h"
#include "core/sensors/sensor_types.h"

namespace seekmap::navgraph {

struct NavGraphOptions {
  // Defaults: 2.0, 0.5, 0.3, 0.6, 0.3, 0.15, 0.2 metres.
  double node_spacing_m = 2.0;
  double min_node_spacing_m = 0.5;
  // The robot is in a door node's region only this close to it.
  double door_region_radius_m = 0.3;
  double door_merge_distance_m = 0.6;
  double door_crossing_extension_m = 0.3;
  // A node counts as visible when the scan's beam towards it reaches at least
  // this close to it.
  double visibility_tolerance_m = 0.15;
  double switch_hysteresis_m = 0.2;
  bool detect_doors = true;
  // A visible node is not moved to when the line of sight to it passes an
  // opening narrower than door.max_door_width_m and than 0.7 of the free
  // width where the robot is: reaching it would pass a door the robot has
  // not been seen to cross (e.g. a node just inside a room's door, seen from
  // the corridor driving by). Openings are measured on the scan returns of
  // the last opening_memory_m of travel, so that a jamb now beside or behind
  // the 180 degree laser still counts. Default on, 1.5 m
  // (docs/navgraph.md).
  bool opening_check = true;
  double opening_memory_m = 1.5;
  DoorDetectorOptions door;

  // OK, or InvalidArgument naming the field ("navgraph.<field>").
  absl::Status Validate() const;
};

class NavGraphBuilder {
 public:
  // Options must be valid (CHECKed).
  explicit NavGraphBuilder(const NavGraphOptions& options);

  // `pose` = the robot's pose in the map frame at `time_s` (seconds,
  // non-decreasing). `scan` (may be null) was taken at that pose; when it
  // has_poses, the laser mount is inv(robot_pose) * laser_pose, else the
  // laser is assumed at the robot's origin.
  void AddPose(double time_s, const Rigid2& pose, const sensors::LaserScan* scan);

  // A named place (charger, "sofa"), connected to the nearest non-door node.
  // A second place of the same name moves the first and links it to the
  // non-door node nearest its new pose.
  NodeId AddPlace(const std::string& name, const Rigid2& pose);
  NodeId FindPlace(std::string_view name) const;

  const NavGraph& graph() const { return graph_; }
  NodeId current_node() const { return current_; }
  int false_doors_dropped() const { return false_doors_; }

  // Partitions the graph into rooms, keeping ids stable against the last
  // call (and the restored state).
  RoomPartition rooms();
  // New rooms get ids from at least `next` on (ids below it may be named by
  // stored labels although this graph never gave them out).
  void RaiseNextRoomId(int32_t next) {
    last_rooms_.next_room_id = std::max(last_rooms_.next_room_id, next);
  }

  // Graph plus room ids, versioned text ("seekmap_navgraph_state 1").
  // Detector and current-node state are transient and not saved.
  std::string SerializeState() const;
  // InvalidArgument with the line number on malformed input.
  static absl::StatusOr<NavGraphBuilder> Restore(const NavGraphOptions& options,
                                                 std::string_view state);

 private:
  enum class Visibility { kVisible, kUnknown, kBlocked };
  Visibility VisibilityOf(const Eigen::Vector2d& point, const Rigid2& laser_pose,
                          const sensors::LaserScan* scan) const;
  bool CrossesDoor(const Eigen::Vector2d& from, const Node& to) const;
  bool ThroughOpening(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const;
  void MoveTo(NodeId node);
  void HandleDoor(const DoorObservation& door);

  NavGraphOptions options_;
  NavGraph graph_;
  DoorDetector detector_;
  NodeId current_;
  int false_doors_ = 0;
  RoomPartition last_rooms_;
  bool have_last_position_ = false;
  Eigen::Vector2d last_position_ = Eigen::Vector2d::Zero();
  // Recent scan returns, map frame, with the travel at which they were seen.
  std::deque<std::pair<double, Eigen::Vector2d>> recent_points_;
  double travel_m_ = 0.0;
  // Travel at the last stored scan (none yet: any travel is enough).
  double stored_travel_m_ = -std::numeric_limits<double>::infinity();
};

}  // namespace seekmap::navgraph

#endif  // SEEKMAP_CORE_NAVGRAPH_NAV_GRAPH_BUILDER_H_
