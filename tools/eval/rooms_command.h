// `seekmap-eval rooms`: room segmentation by the navigation-graph method
// (core/navgraph) on a floor plan, driven by a simulated coverage tour
// (drivers/sim), written as a 16-bit label image for `rooms-score`.
#ifndef SEEKMAP_TOOLS_EVAL_ROOMS_COMMAND_H_
#define SEEKMAP_TOOLS_EVAL_ROOMS_COMMAND_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/navgraph/grid_doorways.h"
#include "core/navgraph/nav_graph_builder.h"
#include "core/navgraph/room_areas.h"
#include "core/navgraph/segment_rooms.h"
#include "core/navgraph/wall_gaps.h"
#include "core/navgraph/wall_layout.h"
#include "opencv2/core/mat.hpp"

namespace seekmap::eval {

struct SimulatedRoomsOptions {
  std::string map_path;
  double resolution_m = 0.05;
  uint64_t seed = 1;
  // Combine the seed's graph method with door-width openings of the grid.
  bool map_cues = true;
  // With map cues: refute doors whose sides connect in the grid
  // (navgraph::RefuteDoorsNotSeparating).
  bool refute_unseparating_doors = true;
  // Simulation step, seconds; scans at 5 Hz. Default 0.02.
  double time_step_s = 0.02;
  double max_duration_s = 14400.0;
  navgraph::NavGraphOptions graph;
  navgraph::GridDoorwayOptions doorways;
  // With map cues: run the row/column cues in the walls' frame when the
  // walls are turned against the map axes (navgraph::WallFrame).
  bool wall_frame = true;
  // With map cues: the gaps of broken wall lines (navgraph::FindWallGaps)
  // are cuts for the separation test (the laser doors in such walls stay).
  bool wall_gaps = true;
  navgraph::WallGapOptions wall_gap;
  // With wall gaps: > 0 also splits rooms at them into pieces of at least
  // this many square metres (RoomAreaOptions::wall_cuts). Default 8; 0 = off.
  double wall_gap_rooms_m2 = 8.0;
  navgraph::WallLayoutOptions layout;
  double layout_rooms_m2 = 8.0;
  // Rooms touching along this much open border are one room
  // (RoomSegmentationOptions::open_merge_m; 0 = off).
  double open_merge_m = navgraph::RoomSegmentationOptions().open_merge_m;
  double min_cue_room_m2 = navgraph::RoomAreaOptions().min_cue_room_m2;
  // RoomAreaOptions::closed_pieces_only (false: --open-pieces).
  bool closed_pieces_only = navgraph::RoomAreaOptions().closed_pieces_only;
};

struct SimulatedRoomsResult {
  // CV_16UC1 of the map's size (image layout, row 0 = top): room id per
  // free pixel, 0 = none.
  cv::Mat labels;
  int rooms = 0;        // distinct labels in `labels`
  int graph_rooms = 0;  // rooms of the graph partition
  int extra_rooms = 0;  // rooms added by map cues
  int doors = 0;
  int false_doors = 0;
  int map_doorways = 0;
  int wall_gap_cuts = 0;
  int layout_cuts = 0;          // FindWallLayout's (wall_layout.h)
  int open_merges = 0;          // rooms merged across open borders
  double wall_angle_rad = 0.0;  // navgraph::DominantWallAngle of the grid
  int map_refuted_doors = 0;    // laser doors whose jambs are not walls
  int nodes = 0;
  int edges = 0;
  double tour_length_m = 0.0;
  double sim_time_s = 0.0;
  double wall_s = 0.0;
  bool tour_finished = false;
  double coverage = 0.0;
  navgraph::NavGraph graph;
  std::vector<navgraph::DoorCut> map_door_cuts;
  // Wall-gap cuts (navgraph::FindWallGaps), drawn in yellow.
  std::vector<navgraph::DoorCut> wall_gaps;
};

// A colour picture for people: rooms in colours, walls black, graph edges
// grey, waypoints white, doors red, refuted doors blue, map-cue cuts green.
cv::Mat RenderRooms(const SimulatedRoomsResult& result, double resolution_m);

// Loads the map, tours it with the simulator's TRUE pose fed to a
// NavGraphBuilder (scans for door detection), and assigns the map's free
// space to the rooms. Errors name the file.
absl::StatusOr<SimulatedRoomsResult> RunSimulatedRooms(const SimulatedRoomsOptions& options);

std::string RoomsUsage();
// `seekmap-eval rooms ARGS...`; argv[0] = "rooms". 0 ok, 1 failure, 2 usage.
int RunRooms(int argc, char** argv);

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_ROOMS_COMMAND_H_
