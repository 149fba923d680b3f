#include "tools/eval/slam_command.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <variant>
#include <vector>

#include "absl/strings/str_format.h"
#include "core/mapping/map_builder.h"
#include "core/mapping/map_consistency.h"
#include "core/mapping/map_server.h"
#include "daemon/convert/mapping_state.h"
#include "daemon/runtime/mapper.h"
#include "daemon/runtime/sensor_intake.h"
#include "daemon/runtime/sensor_queue.h"
#include "daemon/runtime/serial_worker.h"
#include "drivers/replay/replay_devices.h"
#include "opencv2/core.hpp"
#include "opencv2/imgcodecs.hpp"
#include "tools/eval/peak_rss.h"

namespace seekmap::eval {
namespace {

constexpr const char* kUsage =
    R"(usage: seekmap-eval slam --log FILE --out POSES.txt [--skip-malformed]
                         [--map-out PREFIX [--map-resolution M]]
                         [--state-out FILE] [--until FRACTION]
                         [--consistency-blocks FILE] [--graph-out FILE]

Runs seekmap's graph SLAM (local scan-to-submap matching, loop closure by
branch and bound, sparse pose-graph optimisation on a background worker)
over a CARMEN log (FLASER, ODOM, RAWLASER, ROBOTLASER1) as fast as it can.
Writes one line per laser scan to POSES.txt:
  timestamp x y theta
with the scan's ipc_timestamp exactly as in the log and the optimised robot
pose (metres, radians). Progress goes to stderr; the last line of output
gives the wall time and the real-time factor (log duration / wall time).
A malformed log line is an error with its line number unless
--skip-malformed (then it is skipped and counted).

With --map-out, also writes the occupancy grid of the optimised map in ROS
map_server format: PREFIX.pgm + PREFIX.yaml (default 0.05 m per pixel),
and PREFIX_consistency.png: the map with the endpoints that contradict it
in red (see below).

The consistency line needs no ground truth: every node's scan endpoints
are tested against the map of the nodes seen more than 30 s before or
after it; the share that lands in space those saw as free is the
contradiction ratio (a consistent office map: about 1 %; a corridor
drawn twice: 10 % and more). The worst 30 s block shows where;
--consistency-blocks writes every block's counts (start time, nodes,
agreeing, contradicting, ratio).

With --graph-out, also writes the final pose graph in g2o text form for
solver benchmarks: "VERTEX_SE2 id x y theta" at the local SLAM poses (dead
reckoning, before any loop closure), "FIX id", and one line per enabled
constraint, "EDGE_SE2 from to dx dy dtheta I11 I12 I13 I22 I23 I33" (the
upper triangle of the information) or "EDGE_SE2_HUBER ... scale" for a
constraint under a Huber loss (scale in whitened units).

With --state-out, also writes the mapping state as SaveMap stores it
(format 3: the SLAM map's nodes at their optimised poses), for
seekmap-eval localize. --until F stops reading the log after the fraction F
(0..1] of its bytes (e.g. map the first half, localise in the second).

Score with: seekmap-eval relations --poses POSES.txt --relations FILE.relations
)";

}  // namespace

bool WriteConsistencyImage(const mapping::OccupancyGrid& grid,
                           const std::vector<Eigen::Vector2d>& contradictions,
                           const std::string& path) {
  cv::Mat image(grid.height, grid.width, CV_8UC3);
  for (int j = 0; j < grid.height; ++j) {
    for (int i = 0; i < grid.width; ++i) {
      const int v = grid.at(i, j);
      const uint8_t grey = v < 0 ? 205 : static_cast<uint8_t>(255 - 255 * v / 100);
      image.at<cv::Vec3b>(grid.height - 1 - j, i) = {grey, grey, grey};
    }
  }
  for (const Eigen::Vector2d& p : contradictions) {
    const int i = static_cast<int>(std::floor((p.x() - grid.origin.x()) / grid.resolution_m));
    const int j = static_cast<int>(std::floor((p.y() - grid.origin.y()) / grid.resolution_m));
    if (i < 0 || j < 0 || i >= grid.width || j >= grid.height) continue;
    image.at<cv::Vec3b>(grid.height - 1 - j, i) = {0, 0, 255};
  }
  return cv::imwrite(path, image);
}

int RunSlam(int argc, char** argv) {
  std::string log_path, out_path, map_prefix, state_path, blocks_path, graph_path;
  double until = 1.0;
  double map_resolution_m = 0.05;
  bool skip_malformed = false;
  mapping::MapBuilderOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (arg == "--log" && i + 1 < argc) {
      log_path = argv[++i];
    } else if (arg == "--out" && i + 1 < argc) {
      out_path = argv[++i];
    } else if (arg == "--map-out" && i + 1 < argc) {
      map_prefix = argv[++i];
    } else if (arg == "--map-resolution" && i + 1 < argc) {
      map_resolution_m = std::stod(argv[++i]);
      if (!(map_resolution_m > 0.0)) {
        std::cerr << "seekmap-eval slam: --map-resolution must be > 0\n";
        return 2;
      }
    } else if (arg == "--state-out" && i + 1 < argc) {
      state_path = argv[++i];
    } else if (arg == "--until" && i + 1 < argc) {
      until = std::stod(argv[++i]);
      if (!(until > 0.0 && until <= 1.0)) {
        std::cerr << "seekmap-eval slam: --until must be in (0, 1]\n";
        return 2;
      }
    } else if (arg == "--graph-out" && i + 1 < argc) {
      graph_path = argv[++i];
    } else if (arg == "--consistency-blocks" && i + 1 < argc) {
      blocks_path = argv[++i];
    } else if (arg == "--skip-malformed") {
      skip_malformed = true;
    } else if (arg == "--set" && i + 1 < argc) {
      // Development knob: --set name=value for a few global SLAM options.
      const std::string kv = argv[++i];
      const size_t eq = kv.find('=');
      const std::string key = kv.substr(0, eq);
      const double v = eq == std::string::npos ? 0.0 : std::stod(kv.substr(eq + 1));
      if (key == "sampling_ratio")
        options.sampling_ratio = v;
      else if (key == "optimize_every_n_nodes")
        options.optimize_every_n_nodes = static_cast<int>(v);
      else if (key == "linear_window")
        options.loop_closure_matcher.linear_search_window_m = v;
      else if (key == "angular_window_deg")
        options.loop_closure_matcher.angular_search_window_rad = v * M_PI / 180.0;
      else if (key == "min_score")
        options.loop_closure_matcher.min_score = v;
      else if (key == "max_distance")
        options.max_constraint_distance_m = v;
      else if (key == "huber")
        options.huber_scale = v;
      else if (key == "lc_t")
        options.loop_closure_translation_weight = v;
      else if (key == "lc_r")
        options.loop_closure_rotation_weight = v;
      else if (key == "local_t")
        options.local_pose_translation_weight = v;
      else if (key == "local_r")
        options.local_pose_rotation_weight = v;
      else if (key == "intra_t")
        options.intra_submap_translation_weight = v;
      else if (key == "intra_r")
        options.intra_submap_rotation_weight = v;
      else if (key == "hit")
        options.local.submaps.inserter.hit_probability = v;
      else if (key == "miss")
        options.local.submaps.inserter.miss_probability = v;
      else if (key == "free_space_margin")
        options.local.submaps.inserter.free_space_margin_m = v;
      else if (key == "num_range_data")
        options.local.submaps.num_range_data = static_cast<int>(v);
      else if (key == "refiner_t")
        options.local.scan_refiner.translation_weight = v;
      else if (key == "refiner_r")
        options.local.scan_refiner.rotation_weight = v;
      else if (key == "lc_refiner_t")
        options.loop_closure_refiner.translation_weight = v;
      else if (key == "lc_refiner_r")
        options.loop_closure_refiner.rotation_weight = v;
      else if (key == "reg_pred")
        options.local.regularize_towards_prediction = v != 0.0;
      else if (key == "rtcsm_window")
        options.local.correlative_scan_matcher.linear_search_window_m = v;
      else if (key == "rtcsm_angular_deg")
        options.local.correlative_scan_matcher.angular_search_window_rad = v * M_PI / 180.0;
      else if (key == "rtcsm_r")
        options.local.correlative_scan_matcher.rotation_delta_cost_weight = v;
      else if (key == "verify")
        options.verification.enabled = v != 0.0;
      else if (key == "drift_t0")
        options.verification.drift_translation_base_m = v;
      else if (key == "drift_t1")
        options.verification.drift_translation_per_m = v;
      else if (key == "drift_r0_deg")
        options.verification.drift_rotation_base_rad = v * M_PI / 180.0;
      else if (key == "drift_r1_deg")
        options.verification.drift_rotation_per_m_rad = v * M_PI / 180.0;
      else if (key == "gate")
        options.verification.gate_sigmas = v;
      else if (key == "imm_t")
        options.verification.immediate_translation_m = v;
      else if (key == "imm_r_deg")
        options.verification.immediate_rotation_rad = v * M_PI / 180.0;
      else if (key == "agree_n")
        options.verification.corroboration_neighbours = static_cast<int>(v);
      else if (key == "agree_min")
        options.verification.min_agreeing_neighbours = static_cast<int>(v);
      else if (key == "res_t")
        options.verification.max_residual_translation_m = v;
      else if (key == "res_r_deg")
        options.verification.max_residual_rotation_rad = v * M_PI / 180.0;
      else if (key == "use_rtcsm")
        options.local.use_correlative_scan_matcher = v != 0.0;
      else if (key == "refiner_iterations")
        options.local.scan_refiner.max_num_iterations = static_cast<int>(v);
      else if (key == "missing_ray")
        options.local.range_data.missing_data_ray_length_m = v;
      else if (key == "voxel")
        options.local.range_data.voxel_filter_size_m = v;
      else if (key == "match_voxel")
        options.local.range_data.adaptive_voxel_filter.max_length_m = v;
      else if (key == "match_min_points")
        options.local.range_data.adaptive_voxel_filter.min_num_points = static_cast<int>(v);
      else if (key == "rtcsm_t")
        options.local.correlative_scan_matcher.translation_delta_cost_weight = v;
      else if (key == "max_range")
        options.local.range_data.max_range_m = v;
      else if (key == "lc_voxel")
        options.loop_closure_voxel_filter.max_length_m = v;
      else if (key == "lc_min_points")
        options.loop_closure_voxel_filter.min_num_points = static_cast<int>(v);
      else if (key == "lc_step_range")
        options.loop_closure_matcher.max_range_for_angular_step_m = v;
      else if (key == "matcher_cache_mb")
        options.max_matcher_cache_bytes = static_cast<size_t>(v * 1048576.0);
      else if (key == "lc_hessian")
        options.loop_closure_information_from_hessian = v != 0.0;
      else if (key == "min_info_ratio")
        options.min_information_ratio = v;
      else if (key == "max_iterations")
        options.optimizer.max_iterations = static_cast<int>(v);
      else {
        std::cerr << "seekmap-eval slam: unknown --set key '" << key << "'\n";
        return 2;
      }
    } else {
      std::cerr << "seekmap-eval slam: unknown or incomplete option '" << arg << "'\n" << kUsage;
      return 2;
    }
  }
  if (log_path.empty() || out_path.empty()) {
    std::cerr << "seekmap-eval slam: --log and --out are required\n" << kUsage;
    return 2;
  }

  drivers::CarmenReplayOptions replay_options;
  replay_options.path = log_path;
  replay_options.speed = 0.0;
  replay_options.skip_malformed = skip_malformed;
  drivers::DeviceSet devices = drivers::CreateReplayDevices(replay_options);
  for (drivers::DeviceInterface* d : devices.Devices()) {
    absl::Status s = d->Configure();
    if (s.ok()) s = d->Activate(std::chrono::steady_clock::now());
    if (!s.ok()) {
      std::cerr << "seekmap-eval slam: " << s.message() << "\n";
      return 1;
    }
  }
  drivers::SensorStreamInterface* replay = devices.laser->stream();

  // The daemon's own mapping path: sensor intake -> queue -> mapping loop
  // (MapBuilder) with global SLAM on a serial worker; here the two loops'
  // cycles run back to back instead of on their periods.
  auto worker = std::make_unique<runtime::SerialWorker>("global_slam");
  runtime::SerialWorker* w = worker.get();
  auto builder = mapping::MapBuilder::Create(
      options, [w](std::function<void()> task) { w->Schedule(std::move(task)); });
  if (!builder.ok()) {
    std::cerr << "seekmap-eval slam: " << builder.status().message() << "\n";
    return 1;
  }
  mapping::MapBuilder* map_builder = builder->get();
  runtime::SensorQueue queue(4096);
  runtime::SensorIntake intake(devices.Streams(), &queue);
  runtime::MapperOptions mapper_options;
  mapper_options.mapping = options;
  runtime::Mapper mapping_loop(mapper_options, &queue,
                               {runtime::MappingState{}, std::move(*builder)});
  // Stops the worker before mapping_loop (and its MapBuilder) goes away.
  struct StopWorker {
    std::unique_ptr<runtime::SerialWorker>* worker;
    ~StopWorker() { worker->reset(); }
  } stop_worker{&worker};

  const auto start = std::chrono::steady_clock::now();
  auto last_progress = start;
  while (true) {
    if (until < 1.0 && replay->status().fraction >= until) {
      // Stop reading; integrate what is queued.
      while (queue.FreeSpace() != 4096) mapping_loop.Cycle();
      break;
    }
    intake.Cycle();
    mapping_loop.Cycle();
    const auto progress = replay->status();
    const auto now = std::chrono::steady_clock::now();
    if (now - last_progress > std::chrono::seconds(2)) {
      const auto stats = map_builder->Stats();
      std::cerr << absl::StrFormat(
          "slam: %5.1f%% of the log, %d scans, %d nodes, %d submaps, %d/%d loop closures "
          "(%.1f s), %d optimisations (%.1f s), %zu tasks queued\n",
          100.0 * progress.fraction, stats.scans, stats.nodes, stats.submaps, stats.loop_closures,
          stats.loop_closure_searches, stats.loop_closure_seconds, stats.optimizations,
          stats.optimization_seconds, w->Pending());
      last_progress = now;
    }
    if (progress.state == drivers::StreamState::kFailed) {
      std::cerr << "seekmap-eval slam: " << progress.error << "\n";
      return 1;
    }
    if (progress.state == drivers::StreamState::kFinished && queue.FreeSpace() == 4096) break;
  }
  map_builder->Finish();
  w->WaitIdle();
  const auto end = std::chrono::steady_clock::now();
  const int scan_errors = static_cast<int>(mapping_loop.status()->rejected_scans);

  std::ofstream out(out_path);
  if (!out) {
    std::cerr << "seekmap-eval slam: cannot write " << out_path << ": " << std::strerror(errno)
              << "\n";
    return 1;
  }
  const auto trajectory = map_builder->Trajectory();
  for (const auto& p : trajectory) {
    out << p.timestamp_text
        << absl::StrFormat(" %.6f %.6f %.6f\n", p.pose.x, p.pose.y, p.pose.theta);
  }
  out.close();

  const mapping::MapConsistencyOptions& consistency_options = options.consistency;
  std::vector<Eigen::Vector2d> contradictions;
  const auto consistency_start = std::chrono::steady_clock::now();
  const mapping::MapConsistency consistency = mapping::EvaluateConsistency(
      map_builder->Freeze(), consistency_options, map_prefix.empty() ? nullptr : &contradictions);
  const double consistency_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - consistency_start).count();

  if (!graph_path.empty()) {
    std::ofstream graph(graph_path);
    const mapping::MapBuilder::PoseGraphExport g = map_builder->ExportPoseGraph();
    graph << "# seekmap pose graph of " << log_path << ": " << g.local_poses.size()
          << " nodes at their local SLAM poses, " << g.constraints.size() << " constraints\n";
    for (size_t i = 0; i < g.local_poses.size(); ++i) {
      const Rigid2& p = g.local_poses[i];
      graph << absl::StrFormat("VERTEX_SE2 %d %.9g %.9g %.9g\n", i, p.x, p.y, p.theta);
    }
    for (int64_t id : g.fixed_nodes) graph << "FIX " << id << "\n";
    for (const pose_graph::Constraint& c : g.constraints) {
      const bool huber = c.loss.type == pose_graph::LossType::kHuber;
      const Eigen::Matrix3d& I = c.information;
      graph << absl::StrFormat("%s %d %d %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g",
                               huber ? "EDGE_SE2_HUBER" : "EDGE_SE2", c.from.value, c.to.value,
                               c.measurement.x, c.measurement.y, c.measurement.theta, I(0, 0),
                               I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2));
      if (huber) graph << absl::StrFormat(" %.9g", c.loss.scale);
      graph << "\n";
    }
    if (!graph) {
      std::cerr << "seekmap-eval slam: cannot write " << graph_path << "\n";
      return 1;
    }
  }
  if (!blocks_path.empty()) {
    std::ofstream blocks(blocks_path);
    blocks << "# block_start_s nodes agreeing contradicting contradiction_ratio\n";
    for (const mapping::BlockConsistency& b : consistency.per_block) {
      const int64_t tested = b.agreeing + b.contradicting;
      blocks << absl::StrFormat(
          "%.1f %d %lld %lld %.4f\n", b.start_s - consistency.per_block.front().start_s, b.nodes,
          static_cast<long long>(b.agreeing), static_cast<long long>(b.contradicting),
          tested > 0 ? static_cast<double>(b.contradicting) / tested : 0.0);
    }
    if (!blocks) {
      std::cerr << "seekmap-eval slam: cannot write " << blocks_path << "\n";
      return 1;
    }
  }
  if (!map_prefix.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    const mapping::OccupancyGrid grid = map_builder->RenderOccupancyGrid(map_resolution_m);
    if (absl::Status s = mapping::WriteMapServer(grid, map_prefix); !s.ok()) {
      std::cerr << "seekmap-eval slam: " << s.message() << "\n";
      return 1;
    }
    std::cout << absl::StrFormat(
        "map: %s.pgm + %s.yaml, %d x %d cells of %.3f m, origin (%.3f, %.3f), %zu line "
        "features, rendered in %.1f s\n",
        map_prefix, map_prefix, grid.width, grid.height, grid.resolution_m, grid.origin.x(),
        grid.origin.y(), map_builder->Lines().size(),
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    const std::string image_path = map_prefix + "_consistency.png";
    if (!WriteConsistencyImage(grid, contradictions, image_path)) {
      std::cerr << "seekmap-eval slam: cannot write " << image_path << "\n";
      return 1;
    }
    std::cout << "consistency image: " << image_path
              << " (the map, contradicting endpoints in red)\n";
  }
  if (!state_path.empty()) {
    runtime::MappingState state;
    state.slam_map = std::make_shared<mapping::FrozenMap>(map_builder->Freeze());
    state.laser_scans = static_cast<uint64_t>(map_builder->Stats().scans);
    const std::string blob = convert::SerializeMappingState(state);
    std::ofstream state_out(state_path, std::ios::binary);
    state_out << blob;
    state_out.close();
    if (!state_out) {
      std::cerr << "seekmap-eval slam: cannot write " << state_path << "\n";
      return 1;
    }
    std::cout << absl::StrFormat("state: %s, %zu nodes, %.1f MiB (format %u)\n", state_path,
                                 state.slam_map->nodes.size(), blob.size() / 1048576.0,
                                 convert::kMappingFormatVersion);
  }
  const auto stats = map_builder->Stats();
  const auto progress = replay->status();
  const double wall = std::chrono::duration<double>(end - start).count();
  std::cout << absl::StrFormat(
      "slam: %d scans (%d rejected), %d nodes, %d submaps, %d loop-closure searches, %d loop "
      "closures, %d optimisations (%.1f s), skipped lines %d, peak RSS %.0f MiB\n",
      stats.scans, scan_errors, stats.nodes, stats.submaps, stats.loop_closure_searches,
      stats.loop_closures, stats.optimizations, stats.optimization_seconds,
      static_cast<int>(progress.skipped), PeakRssMiB());
  std::cout << absl::StrFormat(
      "loop closures: %d searches, %d matches refused by the drift gate, %d not corroborated, "
      "%d accepted, %d of them dropped after optimisation as inconsistent\n",
      stats.loop_closure_searches, stats.loop_closures_rejected_drift,
      stats.loop_closures_rejected_uncorroborated, stats.loop_closures,
      stats.loop_closures_dropped);
  std::cout << absl::StrFormat(
      "memory: finished submap grids %.1f MiB, B&B precomputation cache %.1f MiB (%d builds)\n",
      stats.finished_submap_bytes / 1048576.0, stats.matcher_cache_bytes / 1048576.0,
      stats.matcher_builds);
  if (consistency.too_large) {
    std::cout << "consistency: map too large to evaluate\n";
  } else {
    const bool has_worst = consistency.worst_block >= 0;
    std::cout << absl::StrFormat(
        "consistency: %.2f%% of %lld tested endpoints contradict the map seen at other times; "
        "worst %.0f s block %.2f%% (from %.1f s); %d blocks, %.1f s\n",
        100.0 * consistency.contradiction_ratio,
        static_cast<long long>(consistency.agreeing + consistency.contradicting),
        consistency_options.block_duration_s,
        has_worst ? 100.0 * consistency.worst_block_ratio : 0.0,
        has_worst ? consistency.per_block[consistency.worst_block].start_s -
                        consistency.per_block.front().start_s
                  : 0.0,
        consistency.blocks, consistency_seconds);
  }
  std::cout << absl::StrFormat("wall time %.1f s, log %.1f s, real-time factor %.1fx\n", wall,
                               progress.duration_s, wall > 0 ? progress.duration_s / wall : 0.0);
  return 0;
}

}  // namespace seekmap::eval
