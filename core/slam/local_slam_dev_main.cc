// Developer tool (not a product, not installed): runs LocalSlam over a whole
// CARMEN log as fast as possible and prints wall time, real-time factor and,
// given a relations file, the scan-matching-only relations error
// (datasets.md section 2 metric, local poses only, no loop closure).
//
//   local_slam_dev LOG.clf [LOG.relations] [key=value ...]
// keys: window_m, window_deg, step_deg, tw, rw, csm_tw, csm_rw,
//       num_range_data, max_range_m, hit, miss, motion_m, motion_deg,
//       to_prediction (0/1), csm (0/1)

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "core/sensors/carmen_parser.h"
#include "core/slam/local_slam.h"

namespace {

int64_t Micros(double t) { return std::llround(t * 1e6); }

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s LOG.clf [LOG.relations] [key=value ...]\n", argv[0]);
    return 2;
  }
  seekmap::slam::LocalSlamOptions options;
  std::string relations_path;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    const size_t eq = arg.find('=');
    if (eq == std::string::npos) {
      relations_path = arg;
      continue;
    }
    const std::string key = arg.substr(0, eq);
    const double v = std::atof(arg.c_str() + eq + 1);
    auto& csm = options.correlative_scan_matcher;
    if (key == "window_m")
      csm.linear_search_window_m = v;
    else if (key == "window_deg")
      csm.angular_search_window_rad = v * M_PI / 180.0;
    else if (key == "step_deg")
      csm.angular_search_step_rad = v * M_PI / 180.0;
    else if (key == "step_range_m")
      csm.max_range_for_angular_step_m = v;
    else if (key == "csm_tw")
      csm.translation_delta_cost_weight = v;
    else if (key == "csm_rw")
      csm.rotation_delta_cost_weight = v;
    else if (key == "tw")
      options.scan_refiner.translation_weight = v;
    else if (key == "rw")
      options.scan_refiner.rotation_weight = v;
    else if (key == "iters")
      options.scan_refiner.max_num_iterations = static_cast<int>(v);
    else if (key == "num_range_data")
      options.submaps.num_range_data = static_cast<int>(v);
    else if (key == "resolution_m")
      options.submaps.resolution_m = v;
    else if (key == "max_range_m")
      options.range_data.max_range_m = v;
    else if (key == "min_points")
      options.range_data.adaptive_voxel_filter.min_num_points = static_cast<int>(v);
    else if (key == "hit")
      options.submaps.inserter.hit_probability = v;
    else if (key == "miss")
      options.submaps.inserter.miss_probability = v;
    else if (key == "motion_m")
      options.motion_filter.max_distance_m = v;
    else if (key == "motion_deg")
      options.motion_filter.max_angle_rad = v * M_PI / 180.0;
    else if (key == "to_prediction")
      options.regularize_towards_prediction = v != 0.0;
    else if (key == "csm")
      options.use_correlative_scan_matcher = v != 0.0;
    else {
      std::fprintf(stderr, "unknown key %s\n", key.c_str());
      return 2;
    }
  }
  auto slam_or = seekmap::slam::LocalSlam::Create(options);
  if (!slam_or.ok()) {
    std::fprintf(stderr, "%s\n", std::string(slam_or.status().message()).c_str());
    return 2;
  }
  auto& slam = **slam_or;

  // Parse everything first so the timing is SLAM only.
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "cannot open %s\n", argv[1]);
    return 1;
  }
  std::vector<seekmap::sensors::SensorMessage> messages;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    auto parsed = seekmap::sensors::ParseCarmenLine(line);
    if (!parsed.ok()) {
      std::fprintf(stderr, "%s:%d: %s\n", argv[1], line_number,
                   std::string(parsed.status().message()).c_str());
      return 1;
    }
    if (parsed->has_value()) messages.push_back(std::move(**parsed));
  }

  std::map<int64_t, seekmap::Rigid2> poses;
  int num_scans = 0, num_nodes = 0;
  double first_t = 0, last_t = 0, score_sum = 0;
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  for (const auto& message : messages) {
    if (const auto* odom = std::get_if<seekmap::sensors::OdometryReading>(&message)) {
      slam.AddOdometry(*odom);
      continue;
    }
    const auto& scan = std::get<seekmap::sensors::LaserScan>(message);
    auto result = slam.AddScan(scan);
    if (!result.ok()) {
      std::fprintf(stderr, "%s\n", std::string(result.status().message()).c_str());
      continue;
    }
    if (num_scans == 0) first_t = scan.timestamp_s;
    last_t = scan.timestamp_s;
    ++num_scans;
    score_sum += result->match_score;
    if (result->insertion.has_value()) ++num_nodes;
    poses[Micros(scan.timestamp_s)] = result->local_pose;
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const double duration_s = last_t - first_t;
  std::printf(
      "scans %d nodes %d submaps %d  wall %.3f s  %.1f scans/s  %.3f ms/scan  "
      "real-time factor %.1fx (log %.0f s)  mean match score %.3f\n"
      "cpu %.3f s: %.3f ms/scan, real-time factor %.1fx on one core\n",
      num_scans, num_nodes, slam.submaps().num_submaps(), wall_s, num_scans / wall_s,
      1e3 * wall_s / num_scans, duration_s / wall_s, duration_s, score_sum / num_scans, cpu_s,
      1e3 * cpu_s / num_scans, duration_s / cpu_s);

  if (!relations_path.empty()) {
    std::ifstream rel(relations_path);
    double t1, t2, x, y, z, roll, pitch, yaw;
    double sum_t = 0, sum_r = 0, sum_t2 = 0, max_t = 0;
    double short_t = 0, short_r = 0;
    int n = 0, missing = 0, n_short = 0;
    while (rel >> t1 >> t2 >> x >> y >> z >> roll >> pitch >> yaw) {
      auto a = poses.find(Micros(t1));
      auto b = poses.find(Micros(t2));
      if (a == poses.end() || b == poses.end()) {
        ++missing;
        continue;
      }
      const seekmap::Rigid2 delta = seekmap::Between(a->second, b->second);
      const double et = std::hypot(delta.x - x, delta.y - y);
      const double er = std::abs(seekmap::NormalizeAngle(delta.theta - yaw)) * 180.0 / M_PI;
      sum_t += et;
      sum_t2 += et * et;
      sum_r += er;
      max_t = std::max(max_t, et);
      ++n;
      // Relations within 10 s measure local SLAM; longer ones need loops.
      if (std::abs(t2 - t1) < 10.0) {
        short_t += et;
        short_r += er;
        ++n_short;
      }
    }
    std::printf(
        "relations %d (missing %d): trans mean %.4f m (sq %.5f, max %.3f)  rot mean %.3f deg\n", n,
        missing, sum_t / n, sum_t2 / n, max_t, sum_r / n);
    std::printf("short relations (<10 s) %d: trans mean %.4f m  rot mean %.3f deg\n", n_short,
                short_t / n_short, short_r / n_short);
  }
  return 0;
}
