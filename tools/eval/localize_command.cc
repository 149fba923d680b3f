#include "tools/eval/localize_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/mapping/localizer.h"
#include "core/mapping/map_consistency.h"
#include "core/mapping/map_server.h"
#include "daemon/convert/mapping_state.h"
#include "daemon/runtime/mapper.h"
#include "daemon/runtime/sensor_intake.h"
#include "daemon/runtime/sensor_queue.h"
#include "daemon/runtime/serial_worker.h"
#include "drivers/replay/replay_devices.h"
#include "tools/eval/localization_judge.h"
#include "tools/eval/peak_rss.h"
#include "tools/eval/relations_metric.h"
#include "tools/eval/slam_command.h"

namespace seekmap::eval {
namespace {

constexpr const char* kUsage =
    R"(usage: seekmap-eval localize --state STATE --log FILE --out POSES.txt
                             [--from FRACTION] [--check-every N] [--trace FILE]
                             [--skip-malformed]
                             [--truth FULL.poses --truth-frame MAP.poses
                              [--errors-out FILE]]
                             [--extend [--map-out PREFIX]]

Localises in a saved map: STATE is a stored mapping state with its SLAM map
(seekmap-eval slam --state-out, or a map the daemon saved), FILE a CARMEN log
of the same building. Runs the daemon's mapping loop in localisation mode
(odometry prediction, scan matching against the map; the start is unknown,
so the pose is first found by a global branch-and-bound search over the
whole map and every heading, on a worker as in the daemon). Log lines before
the fraction --from of the file are skipped (map the first half with
seekmap-eval slam --until 0.5, localise in the second with --from 0.5).

Writes "timestamp x y theta" for every scan while localised (score the
tracking with seekmap-eval relations --allow-missing). With --check-every N
every N-th localised scan is also relocalised from scratch (global search,
synchronous) and compared with the tracked pose: the global search's
success rate (within 0.3 m and 3 deg) and time per search. --trace writes
"timestamp localised score x y theta hypotheses" for every scan.

--truth judges the run: FULL.poses are reference poses for the whole log
(seekmap-eval slam --out over all of it), MAP.poses the trajectory of the
map's own SLAM run (seekmap-eval slam --until 0.5 --out); each reference
pose is taken into the map's frame by the transform between the two runs
at the nearest shared poses (the runs agree locally, not to the decimetre
across a building). Prints the localised scans that were
correct (< 0.5 m and 5 deg), wrong (> 1 m or 10 deg: a wrong fix reported
as certain), and the time to the first correct fix; --errors-out writes
every scan's error ("timestamp localised hypotheses error_m error_deg").

--extend runs the daemon's default for a loaded map: once localised, map on
in it (a builder grown from the map takes over at the localised pose; the
stored nodes stay fixed). Prints the grown map's nodes and its consistency;
--map-out PREFIX writes it as PREFIX.pgm/.yaml and PREFIX_consistency.png.
Without --extend the map never changes (extend_loaded_maps false).
)";

absl::StatusOr<std::vector<TimedPose>> ReadPoses(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    return absl::NotFoundError(absl::StrCat("cannot read ", path, ": ", std::strerror(errno)));
  std::stringstream text;
  text << in.rdbuf();
  return ParsePoses(text.str(), path);
}

}  // namespace

int RunLocalize(int argc, char** argv) {
  std::string state_path, log_path, out_path, trace_path, truth_path, truth_frame_path, errors_path;
  double from = 0.0;
  int check_every = 0;
  bool skip_malformed = false, extend = false;
  std::string map_prefix;
  mapping::LocalizerOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (arg == "--state" && i + 1 < argc) {
      state_path = argv[++i];
    } else if (arg == "--log" && i + 1 < argc) {
      log_path = argv[++i];
    } else if (arg == "--out" && i + 1 < argc) {
      out_path = argv[++i];
    } else if (arg == "--from" && i + 1 < argc) {
      from = std::stod(argv[++i]);
      if (!(from >= 0.0 && from < 1.0)) {
        std::cerr << "seekmap-eval localize: --from must be in [0, 1)\n";
        return 2;
      }
    } else if (arg == "--check-every" && i + 1 < argc) {
      check_every = std::stoi(argv[++i]);
      if (check_every < 0) {
        std::cerr << "seekmap-eval localize: --check-every must be >= 0\n";
        return 2;
      }
    } else if (arg == "--set" && i + 1 < argc) {
      // Development knob: --set name=value for a few localizer options.
      const std::string kv = argv[++i];
      const size_t eq = kv.find('=');
      const std::string key = kv.substr(0, eq);
      const double v = eq == std::string::npos ? 0.0 : std::stod(kv.substr(eq + 1));
      if (key == "min_tracking_score") {
        options.min_tracking_score = v;
      } else if (key == "min_known") {
        options.min_known_fraction = v;
      } else if (key == "lost_after") {
        options.lost_after_bad_scans = static_cast<int>(v);
      } else if (key == "confirm") {
        options.confirm_after_good_scans = static_cast<int>(v);
      } else if (key == "reloc_min_score") {
        options.relocalization_matcher.min_score = v;
      } else if (key == "local_searches") {
        options.local_searches_before_global = static_cast<int>(v);
      } else if (key == "margin") {
        options.search_score_margin = v;
      } else if (key == "lost_radius") {
        options.lost_radius_m = v;
      } else if (key == "lost_radius_per_m") {
        options.lost_radius_per_m = v;
      } else if (key == "open_after") {
        options.open_map_after_far_searches = static_cast<int>(v);
      } else if (key == "max_hypotheses") {
        options.max_hypotheses = static_cast<int>(v);
      } else if (key == "drop_margin") {
        options.drop_score_margin = v;
      } else if (key == "every") {
        options.relocalize_every_n_scans = static_cast<int>(v);
      } else {
        std::cerr << "seekmap-eval localize: unknown --set key '" << key << "'\n";
        return 2;
      }
    } else if (arg == "--trace" && i + 1 < argc) {
      trace_path = argv[++i];
    } else if (arg == "--truth" && i + 1 < argc) {
      truth_path = argv[++i];
    } else if (arg == "--errors-out" && i + 1 < argc) {
      errors_path = argv[++i];
    } else if (arg == "--truth-frame" && i + 1 < argc) {
      truth_frame_path = argv[++i];
    } else if (arg == "--extend") {
      extend = true;
    } else if (arg == "--map-out" && i + 1 < argc) {
      map_prefix = argv[++i];
    } else if (arg == "--skip-malformed") {
      skip_malformed = true;
    } else {
      std::cerr << "seekmap-eval localize: unknown or incomplete option '" << arg << "'\n"
                << kUsage;
      return 2;
    }
  }
  if (state_path.empty() || log_path.empty() || out_path.empty()) {
    std::cerr << "seekmap-eval localize: --state, --log and --out are required\n" << kUsage;
    return 2;
  }

  if (!map_prefix.empty() && !extend) {
    std::cerr << "seekmap-eval localize: --map-out needs --extend (else the map is the state's)\n";
    return 2;
  }
  if (truth_path.empty() != truth_frame_path.empty()) {
    std::cerr << "seekmap-eval localize: --truth and --truth-frame go together\n";
    return 2;
  }
  // The reference in the map's frame, read before the run (a bad file
  // fails now, not after it).
  std::vector<TimedPose> truth_in_map;
  if (!truth_path.empty()) {
    auto truth = ReadPoses(truth_path);
    auto frame = truth.ok() ? ReadPoses(truth_frame_path) : truth;
    auto in_map = frame.ok() ? ToMapFrame(*truth, *frame) : frame;
    if (!in_map.ok()) {
      std::cerr << "seekmap-eval localize: --truth: " << in_map.status().message() << "\n";
      return 1;
    }
    truth_in_map = *std::move(in_map);
  }

  std::ifstream state_in(state_path, std::ios::binary);
  if (!state_in) {
    std::cerr << "seekmap-eval localize: cannot read " << state_path << ": " << std::strerror(errno)
              << "\n";
    return 1;
  }
  std::stringstream blob;
  blob << state_in.rdbuf();
  auto state = convert::ParseMappingState(convert::kMappingFormatVersion, blob.str(),
                                          navgraph::NavGraphOptions());
  if (!state.ok()) {
    std::cerr << "seekmap-eval localize: " << state_path << ": " << state.status().message()
              << "\n";
    return 1;
  }
  if (!state->slam_map) {
    std::cerr << "seekmap-eval localize: " << state_path << " has no SLAM map\n";
    return 1;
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
      std::cerr << "seekmap-eval localize: " << s.message() << "\n";
      return 1;
    }
  }
  drivers::SensorStreamInterface* replay = devices.laser->stream();

  // The daemon's path: intake -> queue -> mapping loop (here in
  // localisation mode), relocalisation on a serial worker.
  auto worker = std::make_unique<runtime::SerialWorker>("global_slam");
  runtime::SerialWorker* w = worker.get();
  runtime::SensorQueue intake_queue(4096);
  runtime::SensorQueue loop_queue(16);
  runtime::SensorIntake intake(devices.Streams(), &intake_queue);
  const auto t_create = std::chrono::steady_clock::now();
  runtime::MapperOptions mapper_options;
  // Localising only, or (--extend) growing the map once localised.
  mapper_options.slam_enabled = extend;
  mapper_options.extend_loaded_maps = extend;
  const size_t stored_nodes = state->slam_map->nodes.size();
  runtime::Mapper mapping_loop(mapper_options, &loop_queue, {}, nullptr,
                               [w](std::function<void()> task) { w->Schedule(std::move(task)); });
  auto localizer = mapping::Localizer::Create(
      options, state->slam_map, [w](std::function<void()> task) { w->Schedule(std::move(task)); });
  if (!localizer.ok()) {
    std::cerr << "seekmap-eval localize: " << localizer.status().message() << "\n";
    return 1;
  }
  const double create_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_create).count();
  std::shared_ptr<mapping::Localizer> loc = std::move(*localizer);
  state->localizer = loc;
  mapping_loop.Swap({*std::move(state), nullptr});  // this thread is the loop's
  struct StopWorker {
    std::unique_ptr<runtime::SerialWorker>* worker;
    ~StopWorker() { worker->reset(); }
  } stop_worker{&worker};

  std::ofstream out(out_path);
  if (!out) {
    std::cerr << "seekmap-eval localize: cannot write " << out_path << ": " << std::strerror(errno)
              << "\n";
    return 1;
  }
  std::ofstream trace;
  if (!trace_path.empty()) trace.open(trace_path);
  int scans = 0, localized_scans = 0, first_localized = -1, checks = 0, check_ok = 0;
  double check_seconds = 0.0, first_log_time = -1.0, first_localized_time = -1.0;
  double score_sum = 0.0;
  std::vector<double> scores;
  std::vector<LocalizationStep> steps;
  const auto start = std::chrono::steady_clock::now();
  auto last_progress = start;
  std::vector<sensors::SensorMessage> batch, one(1);
  while (true) {
    intake.Cycle();
    intake_queue.PopUpTo(4096, &batch);
    const bool skipping = replay->status().fraction < from;
    for (auto& message : batch) {
      if (skipping) continue;
      const auto* scan = std::get_if<sensors::LaserScan>(&message);
      one[0] = message;
      loop_queue.PushAll(&one);
      one.resize(1);
      mapping_loop.Cycle();
      if (scan == nullptr) continue;
      ++scans;
      if (first_log_time < 0) first_log_time = scan->timestamp_s;
      const auto snap = mapping_loop.status();
      steps.push_back({scan->timestamp_text, scan->timestamp_s, snap->localized,
                       snap->localization_hypotheses,
                       Rigid2{snap->pose.x, snap->pose.y, snap->pose.theta}});
      if (trace) {
        trace << scan->timestamp_text
              << absl::StrFormat(" %d %.3f %.4f %.4f %.4f %d\n", snap->localized ? 1 : 0,
                                 snap->localization_score, snap->pose.x, snap->pose.y,
                                 snap->pose.theta, snap->localization_hypotheses);
      }
      if (!snap->localized) {
        // The log runs hundreds of times faster than real time: let a
        // pending search finish before the next scan (at real time it takes
        // a few scans' time; printed below).
        w->WaitIdle();
        continue;
      }
      if (first_localized < 0) {
        first_localized = scans;
        first_localized_time = scan->timestamp_s;
      }
      ++localized_scans;
      score_sum += snap->localization_score;
      scores.push_back(snap->localization_score);
      out << scan->timestamp_text
          << absl::StrFormat(" %.6f %.6f %.6f\n", snap->pose.x, snap->pose.y, snap->pose.theta);
      if (check_every > 0 && localized_scans % check_every == 0) {
        const auto t0 = std::chrono::steady_clock::now();
        const auto found = loc->Relocalize(*scan);
        check_seconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ++checks;
        if (found.has_value() &&
            std::hypot(found->pose.x - snap->pose.x, found->pose.y - snap->pose.y) < 0.3 &&
            std::abs(NormalizeAngle(found->pose.theta - snap->pose.theta)) < 3.0 * M_PI / 180.0) {
          ++check_ok;
        }
      }
    }
    batch.clear();
    const auto progress = replay->status();
    const auto now = std::chrono::steady_clock::now();
    if (now - last_progress > std::chrono::seconds(2)) {
      const auto stats = loc->Stats();
      std::cerr << absl::StrFormat(
          "localize: %5.1f%% of the log, %d scans, %d localised, lost %d times, %d/%d "
          "relocalisations, %d/%d checks\n",
          100.0 * progress.fraction, scans, localized_scans, stats.times_lost,
          stats.relocalizations, stats.relocalization_searches, check_ok, checks);
      last_progress = now;
    }
    if (progress.state == drivers::StreamState::kFailed) {
      std::cerr << "seekmap-eval localize: " << progress.error << "\n";
      return 1;
    }
    if (progress.state == drivers::StreamState::kFinished && intake_queue.FreeSpace() == 4096) {
      break;
    }
  }
  w->WaitIdle();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto stats = loc->Stats();
  const auto progress = replay->status();
  const double log_s = (1.0 - from) * progress.duration_s;
  std::cout << absl::StrFormat("map: %zu nodes, grid %d x %d cells, built in %.2f s\n",
                               loc->map()->nodes.size(), loc->occupancy_grid().width,
                               loc->occupancy_grid().height, create_s);
  std::cout << absl::StrFormat(
      "localize: %d scans, %d localised (%.1f%%), first localised at scan %d (%.1f s after the "
      "start), lost %d times, %d scans of unmapped space, mean score %.3f\n",
      scans, localized_scans, scans > 0 ? 100.0 * localized_scans / scans : 0.0, first_localized,
      first_localized_time >= 0 ? first_localized_time - first_log_time : -1.0, stats.times_lost,
      stats.unmapped_scans, localized_scans > 0 ? score_sum / localized_scans : 0.0);
  if (!scores.empty()) {
    std::sort(scores.begin(), scores.end());
    auto pct = [&](double q) { return scores[static_cast<size_t>(q * (scores.size() - 1))]; };
    std::cout << absl::StrFormat("match score of localised scans: 1%% %.3f, 5%% %.3f, 50%% %.3f\n",
                                 pct(0.01), pct(0.05), pct(0.5));
  }
  std::cout << absl::StrFormat(
      "relocalisation on the worker: %d searches, %d found, %.2f s per search\n",
      stats.relocalization_searches, stats.relocalizations,
      stats.relocalization_searches > 0
          ? stats.relocalization_seconds / stats.relocalization_searches
          : 0.0);
  if (checks > 0) {
    std::cout << absl::StrFormat(
        "global search from scratch: %d/%d (%.1f%%) within 0.3 m and 3 deg of the tracked pose, "
        "%.2f s per search\n",
        check_ok, checks, 100.0 * check_ok / checks, check_seconds / checks);
  }
  std::cout << absl::StrFormat("ambiguous (several hypotheses): %d scans\n", stats.ambiguous_scans);
  if (!truth_in_map.empty()) {
    std::cout << FormatLocalizationJudgement(JudgeLocalization(steps, truth_in_map));
    if (!errors_path.empty()) {
      std::ofstream errors(errors_path);
      errors << FormatLocalizationErrors(steps, truth_in_map);
      if (!errors) {
        std::cerr << "seekmap-eval localize: cannot write " << errors_path << "\n";
        return 1;
      }
    }
  }
  if (extend) {
    const std::optional<mapping::MapBuilderView> grown = mapping_loop.SlamView();
    if (!grown.has_value()) {
      std::cout << "grown map: none (never localised)\n";
    } else {
      std::vector<Eigen::Vector2d> contradictions;
      const mapping::MapConsistency c = mapping::EvaluateConsistency(
          grown->ConsistencyNodes(), mapper_options.mapping.consistency,
          map_prefix.empty() ? nullptr : &contradictions);
      std::cout << absl::StrFormat(
          "grown map: %zu nodes (%zu stored, %zu new), consistency: %.2f %% of %lld endpoints "
          "contradict the map seen 30 s away\n",
          grown->num_nodes(), stored_nodes, grown->num_nodes() - stored_nodes,
          100.0 * c.contradiction_ratio, static_cast<long long>(c.agreeing + c.contradicting));
      if (!map_prefix.empty()) {
        const mapping::OccupancyGrid grid =
            grown->RenderOccupancyGrid(mapper_options.grid_resolution_m);
        if (absl::Status s = mapping::WriteMapServer(grid, map_prefix); !s.ok()) {
          std::cerr << "seekmap-eval localize: " << s.message() << "\n";
          return 1;
        }
        if (!WriteConsistencyImage(grid, contradictions, map_prefix + "_consistency.png")) {
          std::cerr << "seekmap-eval localize: cannot write " << map_prefix << "_consistency.png\n";
          return 1;
        }
        std::cout << "grown map image: " << map_prefix << ".pgm, " << map_prefix
                  << "_consistency.png\n";
      }
    }
  }
  std::cout << absl::StrFormat("peak RSS %.0f MiB\n", PeakRssMiB());
  std::cout << absl::StrFormat("wall time %.1f s, log %.1f s (approx.), real-time factor %.1fx\n",
                               wall, log_s, wall > 0 ? log_s / wall : 0.0);
  return 0;
}

}  // namespace seekmap::eval
