#include "tools/eval/rooms_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/navgraph/room_areas.h"
#include "core/navgraph/room_partition.h"
#include "core/navgraph/segment_rooms.h"
#include "drivers/sim/explorer.h"
#include "drivers/sim/laser_sim.h"
#include "drivers/sim/sim_robot.h"
#include "drivers/sim/world.h"
#include "opencv2/core.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace seekmap::eval {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

int UsageError(const std::string& message) {
  std::fprintf(stderr, "seekmap-eval rooms: %s\n\n%s", message.c_str(), RoomsUsage().c_str());
  return kExitUsage;
}

bool ParseDouble(const std::string& text, double* out) {
  char* end = nullptr;
  *out = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && std::isfinite(*out);
}

}  // namespace

absl::StatusOr<SimulatedRoomsResult> RunSimulatedRooms(const SimulatedRoomsOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (absl::Status s = options.graph.Validate(); !s.ok()) return s;
  if (!(options.time_step_s > 0.0 && options.time_step_s <= 0.1)) {
    return absl::InvalidArgumentError("time step must be in (0, 0.1] s");
  }
  absl::StatusOr<drivers::sim::World> world =
      drivers::sim::World::FromImage(options.map_path, options.resolution_m);
  if (!world.ok()) return world.status();

  drivers::sim::SimRobotOptions robot_options;
  drivers::sim::ExplorerOptions explorer_options;
  explorer_options.robot_radius_m = robot_options.radius_m;
  const std::optional<sensors::Pose2> start = drivers::sim::Explorer::DefaultStartPose(
      *world, robot_options.radius_m + explorer_options.safety_margin_m);
  if (!start.has_value()) {
    return absl::FailedPreconditionError(
        absl::StrFormat("%s: no free space wide enough for the robot", options.map_path));
  }
  drivers::sim::SimRobot robot(&*world, robot_options, *start, options.seed);
  drivers::sim::LaserSimOptions laser_options;
  drivers::sim::LaserSim laser(&*world, laser_options, options.seed + 1);
  drivers::sim::Explorer explorer(&*world, explorer_options, *start);
  navgraph::NavGraphBuilder builder(options.graph);

  const double dt = options.time_step_s;
  const int64_t steps_per_scan =
      std::max<int64_t>(1, std::llround(1.0 / (laser_options.scan_rate_hz * dt)));
  sensors::LaserScan scan;
  int64_t step = 0;
  for (; step * dt < options.max_duration_s && !explorer.finished(); ++step) {
    const double t = step * dt;
    if (step % steps_per_scan == 0) {
      const sensors::Pose2 truth = robot.true_pose();
      const sensors::Pose2 laser_pose = drivers::sim::Compose(truth, laser.mount());
      laser.Scan(laser_pose, &scan);
      explorer.Observe(laser_pose, scan);
      scan.timestamp_s = t;
      scan.has_poses = true;
      scan.robot_pose = truth;
      scan.laser_pose = laser_pose;
      builder.AddPose(t, Rigid2{truth.x, truth.y, truth.theta}, &scan);
    }
    const drivers::sim::Explorer::Command c =
        explorer.Update(robot.true_pose(), t, robot.collided());
    robot.SetCommand(c.v_mps, c.omega_radps);
    robot.Step(dt);
  }

  // The occupancy grid is the floor plan's free space.
  navgraph::FreeSpaceGrid grid;
  grid.width = world->width_cells();
  grid.height = world->height_cells();
  grid.resolution_m = world->resolution_m();
  grid.free.resize(static_cast<size_t>(grid.width) * grid.height);
  for (int cy = 0; cy < grid.height; ++cy) {
    for (int cx = 0; cx < grid.width; ++cx) {
      grid.free[cy * grid.width + cx] = world->IsOccupied(cx, cy) ? 0 : 1;
    }
  }
  navgraph::RoomSegmentationOptions segmentation_options;
  segmentation_options.map_cues = options.map_cues;
  segmentation_options.refute_unseparating_doors = options.refute_unseparating_doors;
  segmentation_options.doorways = options.doorways;
  segmentation_options.areas.min_cue_room_m2 = options.min_cue_room_m2;
  segmentation_options.areas.closed_pieces_only = options.closed_pieces_only;
  segmentation_options.wall_frame = options.wall_frame;
  segmentation_options.wall_gaps = options.wall_gaps;
  segmentation_options.wall_gap = options.wall_gap;
  segmentation_options.wall_gap_rooms_m2 = options.wall_gap_rooms_m2;
  segmentation_options.layout = options.layout;
  segmentation_options.layout_rooms_m2 = options.layout_rooms_m2;
  segmentation_options.open_merge_m = options.open_merge_m;
  // One-shot: no previous areas, so the extra rooms keep the ids right after
  // the graph rooms' (the label image's values).
  navgraph::RoomSegmentation segmentation = navgraph::SegmentRooms(
      grid, builder.graph(), navgraph::RoomPartition(), segmentation_options);
  const navgraph::NavGraph& graph = segmentation.graph;
  const navgraph::RoomPartition& partition = segmentation.partition;
  const navgraph::RoomAreas& areas = segmentation.areas;
  SimulatedRoomsResult result;
  result.map_refuted_doors = segmentation.map_refuted_doors;
  result.map_doorways = segmentation.map_doorways;
  result.wall_gap_cuts = static_cast<int>(segmentation.wall_gaps.size());
  result.layout_cuts = static_cast<int>(segmentation.layout_cuts.size());
  result.open_merges = segmentation.open_merges;
  result.wall_gaps = segmentation.wall_gaps;
  result.wall_angle_rad = segmentation.wall_angle_rad;

  result.labels = cv::Mat(grid.height, grid.width, CV_16U, cv::Scalar(0));
  std::set<int32_t> ids;
  for (int cy = 0; cy < grid.height; ++cy) {
    uint16_t* row = result.labels.ptr<uint16_t>(grid.height - 1 - cy);
    for (int cx = 0; cx < grid.width; ++cx) {
      const int32_t v = areas.labels[cy * grid.width + cx];
      row[cx] = static_cast<uint16_t>(std::clamp<int32_t>(v, 0, 65535));
      if (v > 0) ids.insert(v);
    }
  }
  result.rooms = static_cast<int>(ids.size());
  result.graph_rooms = static_cast<int>(partition.rooms.size());
  result.extra_rooms = static_cast<int>(areas.extra_rooms.size());
  result.doors = graph.CountNodes(navgraph::NodeKind::kDoor);
  result.false_doors = graph.CountNodes(navgraph::NodeKind::kFalseDoor);
  result.nodes = static_cast<int>(graph.nodes().size());
  result.edges = static_cast<int>(graph.edges().size());
  result.graph = graph;
  result.map_door_cuts = std::move(segmentation.map_door_cuts);
  result.tour_length_m = robot.distance_travelled_m();
  result.sim_time_s = step * dt;
  result.tour_finished = explorer.finished();
  result.coverage = explorer.coverage();
  result.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

cv::Mat RenderRooms(const SimulatedRoomsResult& result, double resolution_m) {
  const cv::Mat& labels = result.labels;
  cv::Mat image(labels.rows, labels.cols, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int r = 0; r < labels.rows; ++r) {
    for (int c = 0; c < labels.cols; ++c) {
      const uint32_t v = labels.at<uint16_t>(r, c);
      if (v == 0) continue;
      const uint32_t hash = v * 2654435761u;
      image.at<cv::Vec3b>(r, c) =
          cv::Vec3b(80 + (hash & 0x7f), 80 + ((hash >> 8) & 0x7f), 80 + ((hash >> 16) & 0x7f));
    }
  }
  auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(x / resolution_m),
                     labels.rows - 1 - static_cast<int>(y / resolution_m));
  };
  for (const navgraph::Edge& e : result.graph.edges()) {
    const navgraph::Node& a = result.graph.node(e.a);
    const navgraph::Node& b = result.graph.node(e.b);
    cv::line(image, px(a.x_m, a.y_m), px(b.x_m, b.y_m), cv::Scalar(90, 90, 90), 1);
  }
  for (const navgraph::DoorCut& c : result.wall_gaps) {
    cv::line(image, px(c.a.x(), c.a.y()), px(c.b.x(), c.b.y()), cv::Scalar(0, 200, 200), 1);
  }
  for (const navgraph::DoorCut& c : result.map_door_cuts) {
    cv::line(image, px(c.a.x(), c.a.y()), px(c.b.x(), c.b.y()), cv::Scalar(0, 200, 0), 1);
  }
  for (const navgraph::Node& n : result.graph.nodes()) {
    cv::Scalar colour(255, 255, 255);
    if (n.kind == navgraph::NodeKind::kDoor) colour = cv::Scalar(0, 0, 255);
    if (n.kind == navgraph::NodeKind::kFalseDoor) colour = cv::Scalar(255, 0, 0);
    if (n.kind == navgraph::NodeKind::kDoor || n.kind == navgraph::NodeKind::kFalseDoor) {
      cv::line(image, px(n.door.ax_m, n.door.ay_m), px(n.door.bx_m, n.door.by_m), colour, 1);
    }
    cv::circle(image, px(n.x_m, n.y_m), 2, colour, cv::FILLED);
  }
  return image;
}

std::string RoomsUsage() {
  return "usage: seekmap-eval rooms --map MAP.png --out LABELS.png [--resolution 0.05]\n"
         "                          [--seed N] [--no-map-cues] [--time-step S]\n"
         "\n"
         "Room segmentation of a floor plan by the navigation-graph method (core/navgraph):\n"
         "a simulated robot (drivers/sim: differential drive, LMS200-like laser, coverage\n"
         "explorer) tours the map as fast as possible; its TRUE pose (not odometry, no SLAM)\n"
         "and its scans feed a NavGraphBuilder (waypoint nodes, door detection when passing\n"
         "narrow openings, false doors refuted by loops); rooms = graph components between\n"
         "doors. The occupancy grid is the FLOOR PLAN's free space (grey >= 250), not the\n"
         "space the laser saw; each free cell takes the room of the geodesically nearest node\n"
         "with doors as cuts. With map cues (default) door-width openings found in the grid\n"
         "add cuts and rooms; --no-map-cues gives the seed-only result.\n"
         "\n"
         "  --map MAP.png      floor plan (grey >= 250 free)\n"
         "  --out LABELS.png   16-bit grey PNG of the map's size: room id per free pixel,\n"
         "                     0 = none (score with `seekmap-eval rooms-score`)\n"
         "  --resolution R     metres per pixel (default 0.05)\n"
         "  --seed N           noise seed of the simulator (default 1)\n"
         "  --no-map-cues      seed-only: rooms from the graph alone\n"
         "  --time-step S      simulation step, seconds, (0, 0.1] (default 0.02)\n"
         "  --debug-image F    also write a colour picture of rooms, graph and doors\n"
         "  --door-max-width M         widest opening the laser door detector accepts\n"
         "  --node-spacing M, --min-node-spacing M   graph node spacing (NavGraphOptions)\n"
         "  --doorway-min-width M, --doorway-max-width M, --doorway-depth M,\n"
         "  --doorway-widen M, --min-wall M, --min-long-wall M, --min-cue-room M2\n"
         "                             map-cue parameters (core/navgraph/grid_doorways.h)\n"
         "  --open-pieces              a room's piece the cuts part from it is a room even\n"
         "                             when it lies open to another room's main part\n"
         "                             (RoomAreaOptions::closed_pieces_only off)\n"
         "  --no-opening-check         move to nodes seen through openings of door width\n"
         "                             too (NavGraphOptions::opening_check off)\n"
         "  --no-separation-test       keep laser doors one can walk around in the grid\n"
         "  --no-wall-frame            grid cues along the map's rows and columns even when\n"
         "                             its walls are turned (core/navgraph/wall_frame.h)\n"
         "  --no-wall-gaps             no wall-gap cue (separation test, room splits)\n"
         "  --wall-gap-rooms M2        also split rooms at wall gaps into pieces >= M2\n"
         "                             (default 8; 0: off)\n"
         "  --wall-min-length M, --wall-min-fill F, --wall-max-gap M, --wall-band N,\n"
         "  --wall-side N              wall-gap parameters (core/navgraph/wall_gaps.h)\n"
         "  --layout-rooms M2          split rooms where the walls' layout separates them\n"
         "                             into pieces >= M2 (default 8; 0: off)\n"
         "  --layout-min-length M, --layout-max-gap M, --layout-min-fill F,\n"
         "  --layout-merge M, --layout-min-cover F\n"
         "                             wall-layout parameters (core/navgraph/wall_layout.h)\n"
         "  --open-merge M             rooms whose areas touch along >= M metres of border\n"
         "                             that no cut crosses (in one layout room) are one room\n"
         "                             (default 1.5; 0: off)\n"
         "\n"
         "Prints rooms, doors, nodes, tour length and time. Exit status: 0 ok, 1 the map\n"
         "cannot be read or the label image not written, 2 usage.\n";
}

int RunRooms(int argc, char** argv) {
  SimulatedRoomsOptions options;
  std::string out_path, debug_path;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    std::string text;
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) return false;
      *out = argv[++i];
      return true;
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(RoomsUsage().c_str(), stdout);
      return kExitOk;
    } else if (arg == "--map") {
      if (!value(&options.map_path)) return UsageError("--map needs a file");
    } else if (arg == "--out") {
      if (!value(&out_path)) return UsageError("--out needs a file");
    } else if (arg == "--resolution") {
      if (!value(&text) || !ParseDouble(text, &options.resolution_m) ||
          !(options.resolution_m > 0.0)) {
        return UsageError("--resolution needs a number > 0");
      }
    } else if (arg == "--seed") {
      double seed = 0;
      if (!value(&text) || !ParseDouble(text, &seed) || seed < 0 || seed != std::floor(seed)) {
        return UsageError("--seed needs an integer >= 0");
      }
      options.seed = static_cast<uint64_t>(seed);
    } else if (arg == "--debug-image") {
      if (!value(&debug_path)) return UsageError("--debug-image needs a file");
    } else if (arg == "--doorway-max-width" || arg == "--doorway-min-width" ||
               arg == "--doorway-depth" || arg == "--doorway-widen" || arg == "--door-max-width" ||
               arg == "--node-spacing" || arg == "--min-node-spacing" || arg == "--min-wall" ||
               arg == "--min-long-wall" || arg == "--min-cue-room") {
      double v = 0;
      if (!value(&text) || !ParseDouble(text, &v) || !(v >= 0.0)) {
        return UsageError(std::string(arg) + " needs a number >= 0");
      }
      if (arg == "--doorway-max-width") options.doorways.max_width_m = v;
      if (arg == "--doorway-min-width") options.doorways.min_width_m = v;
      if (arg == "--doorway-depth") options.doorways.max_depth_m = v;
      if (arg == "--doorway-widen") options.doorways.widen_m = v;
      if (arg == "--door-max-width") options.graph.door.max_door_width_m = v;
      if (arg == "--node-spacing") options.graph.node_spacing_m = v;
      if (arg == "--min-wall") options.doorways.min_wall_m = v;
      if (arg == "--min-long-wall") options.doorways.min_long_wall_m = v;
      if (arg == "--min-cue-room") options.min_cue_room_m2 = v;
      if (arg == "--min-node-spacing") options.graph.min_node_spacing_m = v;
    } else if (arg == "--no-wall-frame") {
      options.wall_frame = false;
    } else if (arg == "--no-wall-gaps") {
      options.wall_gaps = false;
    } else if (arg == "--wall-min-length" || arg == "--wall-min-fill" || arg == "--wall-max-gap" ||
               arg == "--wall-band" || arg == "--wall-side" || arg == "--wall-gap-rooms" ||
               arg == "--layout-rooms" || arg == "--layout-min-length" ||
               arg == "--layout-max-gap" || arg == "--layout-min-fill" || arg == "--layout-merge" ||
               arg == "--layout-min-cover" || arg == "--open-merge") {
      double v = 0;
      if (!value(&text) || !ParseDouble(text, &v) || !(v >= 0.0)) {
        return UsageError(std::string(arg) + " needs a number >= 0");
      }
      if (arg == "--wall-min-length") options.wall_gap.min_length_m = v;
      if (arg == "--wall-min-fill") options.wall_gap.min_fill = v;
      if (arg == "--wall-max-gap") options.wall_gap.max_gap_m = v;
      if (arg == "--wall-band") options.wall_gap.band_cells = static_cast<int>(v);
      if (arg == "--wall-side") options.wall_gap.side_cells = static_cast<int>(v);
      if (arg == "--wall-gap-rooms") options.wall_gap_rooms_m2 = v;
      if (arg == "--layout-rooms") options.layout_rooms_m2 = v;
      if (arg == "--layout-min-length") options.layout.min_length_m = v;
      if (arg == "--layout-max-gap") options.layout.max_gap_m = v;
      if (arg == "--layout-min-fill") options.layout.min_fill = v;
      if (arg == "--layout-merge") options.layout.merge_m = v;
      if (arg == "--layout-min-cover") options.layout.min_cover = v;
      if (arg == "--open-merge") options.open_merge_m = v;
    } else if (arg == "--no-opening-check") {
      options.graph.opening_check = false;
    } else if (arg == "--no-separation-test") {
      options.refute_unseparating_doors = false;
    } else if (arg == "--open-pieces") {
      options.closed_pieces_only = false;
    } else if (arg == "--no-map-cues") {
      options.map_cues = false;
    } else if (arg == "--time-step") {
      if (!value(&text) || !ParseDouble(text, &options.time_step_s) ||
          !(options.time_step_s > 0.0 && options.time_step_s <= 0.1)) {
        return UsageError("--time-step needs a number in (0, 0.1]");
      }
    } else {
      return UsageError("unknown argument '" + std::string(arg) + "'");
    }
  }
  if (options.map_path.empty()) return UsageError("--map is required");
  if (out_path.empty()) return UsageError("--out is required");
  absl::StatusOr<SimulatedRoomsResult> result = RunSimulatedRooms(options);
  if (!result.ok()) {
    std::fprintf(stderr, "seekmap-eval rooms: %s\n",
                 std::string(result.status().message()).c_str());
    return kExitFailure;
  }
  bool written = false;
  try {
    written = cv::imwrite(out_path, result->labels);
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "seekmap-eval rooms: cannot write %s: %s\n", out_path.c_str(), e.what());
    return kExitFailure;
  }
  if (!written) {
    std::fprintf(stderr, "seekmap-eval rooms: cannot write %s\n", out_path.c_str());
    return kExitFailure;
  }
  if (!debug_path.empty() && !cv::imwrite(debug_path, RenderRooms(*result, options.resolution_m))) {
    std::fprintf(stderr, "seekmap-eval rooms: cannot write %s\n", debug_path.c_str());
    return kExitFailure;
  }
  std::printf("map:          %s\n", options.map_path.c_str());
  std::printf("mode:         %s\n", options.map_cues ? "graph + map cues" : "graph only (seed)");
  std::printf("rooms:        %d (graph rooms %d, extra: unreached or cut off by map cues %d)\n",
              result->rooms, result->graph_rooms, result->extra_rooms);
  std::printf("doors:        %d (refuted %d, of which by the map %d; map doorways %d)\n",
              result->doors, result->false_doors, result->map_refuted_doors, result->map_doorways);
  std::printf("wall gaps:    %d cuts (walls at %.1f deg to the map axes)\n", result->wall_gap_cuts,
              result->wall_angle_rad * 180.0 / M_PI);
  std::printf("wall layout:  %d cuts\n", result->layout_cuts);
  std::printf("open merges:  %d rooms merged into a neighbour they touch in the open\n",
              result->open_merges);
  std::printf("nodes:        %d (edges %d)\n", result->nodes, result->edges);
  std::printf("tour:         %.1f m, %.1f simulated s, finished %s, coverage %.1f %%\n",
              result->tour_length_m, result->sim_time_s, result->tour_finished ? "yes" : "no",
              100.0 * result->coverage);
  std::printf("time:         %.2f s wall\n", result->wall_s);
  std::printf("labels:       %s\n", out_path.c_str());
  return kExitOk;
}

}  // namespace seekmap::eval
