#include "tools/eval/search_command.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "daemon/runtime/object_pipeline.h"
#include "daemon/runtime/runtime.h"
#include "daemon/runtime/tasks/coverage_tour_task.h"
#include "daemon/runtime/tasks/search_task.h"
#include "drivers/sim/camera_renderer.h"
#include "drivers/sim/object_views.h"
#include "drivers/sim/simulator.h"
#include "drivers/sim/world.h"
#include "opencv2/imgcodecs.hpp"

namespace seekmap::eval {
namespace {

namespace sim = drivers::sim;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

// The eight KO8 multi-view objects.
const char* const kObjects[] = {"bakingpan", "colander", "cup",    "pitcher",
                                "saucepan",  "scissors", "shaker", "thermos"};

struct Options {
  std::string data_dir;
  std::string floor_plan;
  int configs = 6;
  uint64_t seed = 1;
  std::vector<std::string> strategies = {"seed", "ours"};
  int threads = 1;
};

struct Placement {
  std::string name;
  double x = 0, y = 0, z = 0, yaw_deg = 0;
  bool taught = false;
};

// One taught object's outcome in one configuration and strategy.
struct Outcome {
  int config = 0;
  std::string name;
  bool visible = false;
  bool detected = false;
  double error_m = -1;
  double time_to_detection_s = -1;
  int false_sightings = 0;
  bool false_place = false;  // placed more than 0.5 m from the truth
};

struct RunResult {
  std::vector<Outcome> objects;
  double total_s = 0;
  std::string failure;
};

std::string Png(const cv::Mat& image) {
  std::vector<uint8_t> bytes;
  cv::imencode(".png", image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

// Seeded placements: four taught, four distractors, each on a random
// furniture top (30-120 cm high), at least 0.3 m from the others.
std::vector<Placement> Place(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::string> names(std::begin(kObjects), std::end(kObjects));
  std::shuffle(names.begin(), names.end(), rng);
  std::vector<sim::Furniture> tops;
  for (const sim::Furniture& f : sim::World::BuiltInFlatFurniture()) {
    if (f.height_m > 0.3 && f.height_m < 1.2 && f.x1_m - f.x0_m > 0.3 && f.y1_m - f.y0_m > 0.3) {
      tops.push_back(f);
    }
  }
  std::vector<Placement> out;
  for (size_t i = 0; i < names.size(); ++i) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const sim::Furniture& f = tops[rng() % tops.size()];
      Placement p{names[i],
                  f.x0_m + 0.12 + u(rng) * (f.x1_m - f.x0_m - 0.24),
                  f.y0_m + 0.12 + u(rng) * (f.y1_m - f.y0_m - 0.24),
                  f.height_m,
                  u(rng) * 360.0,
                  i < 4};
      const bool apart = std::all_of(out.begin(), out.end(), [&](const Placement& q) {
        return std::hypot(q.x - p.x, q.y - p.y) >= 0.3;
      });
      if (apart) {
        out.push_back(p);
        break;
      }
    }
  }
  return out;
}

// Teaches `name` as a user would: on the kitchen table, the robot's camera
// 1 m away at 2x, a picture without and one with it.
absl::StatusOr<runtime::LoadedObject> Teach(const std::string& dir, const std::string& name,
                                            uint64_t id, const std::vector<cv::Mat>& textures,
                                            const runtime::ObjectPipelineOptions& options) {
  absl::StatusOr<sim::ObjectViews> views =
      sim::LoadObjectViews(dir + "/ko8_views/train/" + name, name);
  if (!views.ok()) return views.status();
  const sim::World flat = sim::World::BuiltInFlat();
  const sim::CameraRenderer scene(flat, sim::World::BuiltInFlatFurniture(),
                                  {{std::make_shared<sim::ObjectViews>(*views), 1.7, 2.0, 0.75, 0}},
                                  textures);
  const sim::CameraView teach = sim::LookAt(2.7, 2.0, 1.1, 1.7, 2.0, 0.8, 2.0);
  absl::StatusOr<runtime::TaughtObject> taught = runtime::TeachObject(
      name, Png(scene.Render(teach)), Png(scene.Render(teach, nullptr, 0)), "", false, options);
  if (!taught.ok()) return taught.status();
  return runtime::LoadObject(id, name, *taught->model);
}

RunResult RunOne(const Options& o, int config, const std::string& strategy,
                 const std::vector<cv::Mat>& textures) {
  RunResult result;
  const std::vector<Placement> placed = Place(o.seed * 1000 + static_cast<uint64_t>(config));
  drivers::SimulatorOptions sim_options;
  sim_options.speed = 0.0;
  sim_options.seed = o.seed + static_cast<uint64_t>(config);
  sim_options.scene.photos_dir = o.data_dir;
  for (const Placement& p : placed) {
    sim_options.scene.objects.push_back({p.name, p.x, p.y, p.z, p.yaw_deg});
  }
  runtime::RuntimeOptions options;
  options.mapper.products_period = std::chrono::milliseconds(500);
  options.search =
      strategy == "seed" ? runtime::SearchTaskOptions::Seed() : runtime::SearchTaskOptions();
  runtime::SearchRequest request;
  for (size_t i = 0; i < placed.size(); ++i) {
    if (!placed[i].taught) continue;
    absl::StatusOr<runtime::LoadedObject> model =
        Teach(o.data_dir, placed[i].name, i + 1, textures, options.search.pipeline);
    if (!model.ok()) {
      result.failure = absl::StrCat("teaching ", placed[i].name, ": ", model.status().message());
      return result;
    }
    request.objects.push_back(*std::move(model));
  }
  std::shared_ptr<drivers::Simulator> simulator;
  drivers::DeviceSet devices = drivers::CreateSimulatorDevices(sim_options, &simulator);
  std::vector<std::unique_ptr<runtime::TaskInterface>> tasks;
  tasks.push_back(std::make_unique<runtime::CoverageTourTask>(
      simulator, devices.base.get(), sim_options.explorer, /*end_scenario=*/false));
  absl::StatusOr<std::unique_ptr<runtime::Runtime>> rt = runtime::Runtime::Create(
      options, std::move(devices), std::move(tasks), runtime::MappingState());
  if (!rt.ok() || !(*rt)->Start().ok()) {
    result.failure = rt.ok() ? "the runtime did not start" : std::string(rt.status().message());
    return result;
  }
  runtime::SearchTask* search = (*rt)->search();
  // Start once the tour is over (FailedPrecondition while it drives).
  absl::StatusOr<uint64_t> id = absl::UnknownError("not started");
  const auto wall = std::chrono::steady_clock::now();
  double start_s = 0;
  while (std::chrono::steady_clock::now() - wall < std::chrono::minutes(10)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    if ((*rt)->mapper().products()->graph.nodes().empty()) continue;
    start_s = (*rt)->mapper().status()->last_scan_time_s;
    auto ticket = search->commands().Post<uint64_t>([request](runtime::SearchTask& t) {
      return t.Start(request, std::chrono::steady_clock::now());
    });
    id = runtime::Await(ticket, std::chrono::seconds(10), "search");
    if (id.ok() || id.status().code() != absl::StatusCode::kFailedPrecondition) break;
  }
  if (!id.ok()) {
    result.failure = absl::StrCat("the search did not start: ", id.status().message());
    (*rt)->Stop();
    return result;
  }
  std::shared_ptr<const runtime::SearchStatus> status = search->status();
  int last_views = -1;
  while (status->state == runtime::SearchState::kRunning &&
         std::chrono::steady_clock::now() - wall < std::chrono::minutes(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    status = search->status();
    if (status->views_done != last_views && status->views_done % 10 == 0) {
      std::fprintf(stderr, "  config %d %s: views %d/%d, %zu sightings\n", config, strategy.c_str(),
                   status->views_done, status->views_planned, status->sightings.size());
      last_views = status->views_done;
    }
  }
  result.total_s = (*rt)->mapper().status()->last_scan_time_s - start_s;
  if (status->state != runtime::SearchState::kSucceeded) {
    result.failure = absl::StrCat("search ", std::string(runtime::SearchStateName(status->state)),
                                  ": ", status->message);
  }
  // Truth in the map frame (which starts at the robot's true start pose).
  const sensors::Pose2 s0 = simulator->start_pose();
  const auto to_map = [&](double wx, double wy) {
    const double c = std::cos(s0.theta), s = std::sin(s0.theta);
    return std::pair<double, double>(c * (wx - s0.x) + s * (wy - s0.y),
                                     -s * (wx - s0.x) + c * (wy - s0.y));
  };
  const auto to_world = [&](double mx, double my) {
    const double c = std::cos(s0.theta), s = std::sin(s0.theta);
    return std::pair<double, double>(s0.x + c * mx - s * my, s0.y + s * mx + c * my);
  };
  // Where views were taken (the candidates' robot positions), world frame.
  std::vector<std::pair<double, double>> stops;
  for (const runtime::CandidateOutcome& c : status->checks) {
    const auto w = to_world(c.robot_pose.x, c.robot_pose.y);
    const bool known = std::any_of(stops.begin(), stops.end(), [&](const auto& s) {
      return std::hypot(s.first - w.first, s.second - w.second) < 0.3;
    });
    if (!known) stops.push_back(w);
  }
  const sim::CameraRenderer& renderer = simulator->renderer();
  for (size_t i = 0; i < placed.size(); ++i) {
    const Placement& p = placed[i];
    if (!p.taught) continue;
    Outcome out;
    out.config = config;
    out.name = p.name;
    // Visible from a stop: at least 200 pixels of it in a 4x view aimed at it.
    for (const auto& [sx, sy] : stops) {
      const double range = std::hypot(p.x - sx, p.y - sy);
      cv::Mat ids;
      renderer.Render(
          sim::LookAt(sx, sy, 1.1, p.x, p.y, p.z + 0.08, std::clamp(range / 0.45, 1.0, 16.0)),
          &ids);
      if (cv::countNonZero(ids == static_cast<int>(i) + 1) >= 200) {
        out.visible = true;
        break;
      }
    }
    const auto [tx, ty] = to_map(p.x, p.y);
    for (const runtime::Sighting& s : status->sightings) {
      if (s.object_id != i + 1) continue;
      const double dx = tx - s.robot_pose.x, dy = ty - s.robot_pose.y;
      const double off = std::abs(-std::sin(s.bearing_rad) * dx + std::cos(s.bearing_rad) * dy);
      if (off > 0.5 || dx * std::cos(s.bearing_rad) + dy * std::sin(s.bearing_rad) < 0) {
        ++out.false_sightings;
      } else if (out.time_to_detection_s < 0) {
        out.time_to_detection_s = s.time_s - start_s;
      }
    }
    for (const runtime::FoundObject& f : status->found) {
      if (f.object_id != i + 1) continue;
      out.error_m = std::hypot(f.position.x_m - tx, f.position.y_m - ty);
      out.detected = out.error_m <= 0.5;
      out.false_place = !out.detected;
    }
    result.objects.push_back(out);
  }
  (*rt)->Stop();
  return result;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

int UsageError(const std::string& message) {
  std::fprintf(stderr, "seekmap-eval search: %s\n\n%s", message.c_str(), SearchUsage().c_str());
  return kExitUsage;
}

}  // namespace

std::string SearchUsage() {
  return "usage: seekmap-eval search [--floor-plan PNG] [--configs N] [--seed S]\n"
         "                           [--strategy seed|ours] [--threads T] [--data DIR]\n"
         "\n"
         "The object search in the simulator: per configuration four taught KO8\n"
         "objects and four distractors on seeded furniture tops of the built-in flat,\n"
         "the search of every room started cold after the coverage tour. Prints a\n"
         "line per object and one summary line per strategy:\n"
         "  summary: strategy S detected D/V visible (P placed), false positives F,\n"
         "  position error median M m p90 Q m, mean time to detection T s, mean total\n"
         "  search time U s\n"
         "Times are simulated seconds. Without --strategy both run on the same\n"
         "placements. --floor-plan is refused for now (furniture is placed in the\n"
         "built-in flat only). --data: the real-data folder (default\n"
         "$SEEKMAP_DATA or ../shared/data); needs objects/ko8_views and\n"
         "objects/ko8_single/negative.\n"
         "Exit status: 0 when the runs completed, 1 when one failed, 2 usage.\n";
}

int RunSearch(int argc, char** argv) {
  Options o;
  const char* env = std::getenv("SEEKMAP_DATA");
  std::string data = env != nullptr && env[0] != '\0' ? env : SEEKMAP_DATA_DEFAULT;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) return false;
      *out = argv[++i];
      return true;
    };
    std::string v;
    if (arg == "--help" || arg == "-h") {
      std::fputs(SearchUsage().c_str(), stdout);
      return kExitOk;
    } else if (arg == "--floor-plan" && value(&v)) {
      o.floor_plan = v;
    } else if (arg == "--configs" && value(&v)) {
      o.configs = std::atoi(v.c_str());
      if (o.configs < 1 || o.configs > 1000) return UsageError("--configs: must be 1..1000");
    } else if (arg == "--seed" && value(&v)) {
      o.seed = std::strtoull(v.c_str(), nullptr, 10);
    } else if (arg == "--strategy" && value(&v)) {
      if (v != "seed" && v != "ours") return UsageError("--strategy: seed or ours, got " + v);
      o.strategies = {v};
    } else if (arg == "--threads" && value(&v)) {
      o.threads = std::atoi(v.c_str());
      if (o.threads < 1 || o.threads > 64) return UsageError("--threads: must be 1..64");
    } else if (arg == "--data" && value(&v)) {
      data = v;
    } else {
      return UsageError("unknown or incomplete option " + arg);
    }
  }
  if (!o.floor_plan.empty()) {
    std::fprintf(stderr,
                 "seekmap-eval search: --floor-plan %s: not supported yet: furniture and objects "
                 "are placed in the built-in flat only (docs/search.md)\n",
                 o.floor_plan.c_str());
    return kExitFailure;
  }
  o.data_dir = data + "/objects";
  if (!std::filesystem::exists(o.data_dir + "/ko8_views/train")) {
    std::fprintf(stderr, "seekmap-eval search: %s/ko8_views/train: not found (--data)\n",
                 o.data_dir.c_str());
    return kExitFailure;
  }
  std::vector<cv::Mat> textures;
  for (int i = 1; i <= 24; ++i) {
    const std::string path =
        absl::StrFormat("%s/ko8_single/negative/negative_%06d.jpg", o.data_dir, 3 * i);
    textures.push_back(cv::imread(path, cv::IMREAD_COLOR));
    if (textures.back().empty()) {
      std::fprintf(stderr, "seekmap-eval search: %s: cannot read\n", path.c_str());
      return kExitFailure;
    }
  }
  bool failed = false;
  for (const std::string& strategy : o.strategies) {
    std::vector<RunResult> runs(static_cast<size_t>(o.configs));
    std::vector<std::thread> workers;
    std::atomic<int> next{0};
    for (int t = 0; t < o.threads; ++t) {
      workers.emplace_back([&] {
        for (int c = next++; c < o.configs; c = next++) {
          runs[static_cast<size_t>(c)] = RunOne(o, c, strategy, textures);
        }
      });
    }
    for (std::thread& w : workers) w.join();
    int placed = 0, visible = 0, detected = 0, false_positives = 0;
    std::vector<double> errors, detection_times, totals;
    std::printf("%-8s %-6s %-10s %-7s %-8s %-9s %-14s %s\n", "strategy", "config", "object",
                "visible", "detected", "error m", "detection s", "false sightings");
    for (const RunResult& r : runs) {
      if (!r.failure.empty()) {
        std::fprintf(stderr, "seekmap-eval search: %s\n", r.failure.c_str());
        failed = true;
      }
      totals.push_back(r.total_s);
      for (const Outcome& out : r.objects) {
        ++placed;
        visible += out.visible;
        detected += out.detected;
        false_positives += out.false_sightings + (out.false_place ? 1 : 0);
        if (out.detected) errors.push_back(out.error_m);
        if (out.detected && out.time_to_detection_s >= 0) {
          detection_times.push_back(out.time_to_detection_s);
        }
        std::printf("%-8s %-6d %-10s %-7s %-8s %-9s %-14s %d\n", strategy.c_str(), out.config,
                    out.name.c_str(), out.visible ? "yes" : "no", out.detected ? "yes" : "no",
                    out.error_m >= 0 ? absl::StrFormat("%.2f", out.error_m).c_str() : "-",
                    out.time_to_detection_s >= 0
                        ? absl::StrFormat("%.0f", out.time_to_detection_s).c_str()
                        : "-",
                    out.false_sightings);
      }
    }
    const auto mean = [](const std::vector<double>& v) {
      return v.empty() ? NAN : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    };
    std::printf(
        "summary: strategy %s detected %d/%d visible (%d placed), false positives %d, position "
        "error median %.2f m p90 %.2f m, mean time to detection %.0f s, mean total search time "
        "%.0f s\n",
        strategy.c_str(), detected, visible, placed, false_positives, Quantile(errors, 0.5),
        Quantile(errors, 0.9), mean(detection_times), mean(totals));
    std::fflush(stdout);
  }
  return failed ? kExitFailure : kExitOk;
}

}  // namespace seekmap::eval
