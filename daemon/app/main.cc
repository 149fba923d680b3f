// seekmapd: the seekmap daemon. Usage: seekmapd --help.
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <string_view>
#include <thread>

#include "absl/strings/str_cat.h"
#include "core/common/heap_policy.h"
#include "daemon/app/daemon.h"
#include "daemon/app/notifier.h"
#include "daemon/config/config.h"
#include "daemon/runtime/log.h"

#ifndef SEEKMAP_VERSION
#define SEEKMAP_VERSION "unknown"
#endif

namespace {

using seekmap::config::FlagOverrides;
using seekmap::runtime::LogError;
using seekmap::runtime::LogInfo;

constexpr const char* kUsage = R"(usage: seekmapd [OPTIONS]

The seekmap daemon: mapping, rooms and object search for a service robot,
served over gRPC (with reflection and grpc.health.v1) and REST/JSON.

Options (a flag wins over the configuration file):
  --config FILE          configuration in protobuf text format
                         (default /etc/seekmap/seekmapd.conf; missing is fine
                         for the default path, an error for an explicit one)
  --state-dir DIR        SQLite store directory (default /var/lib/seekmap)
  --listen ADDR          gRPC address HOST:PORT or unix:/path
                         (default 127.0.0.1:50051; port 0 = pick a free one)
  --rest-listen ADDR     REST/JSON address HOST:PORT, or "off"
                         (default 127.0.0.1:8080; port 0 = pick a free one)
  --replay FILE          replay a CARMEN log (.clf) as the sensor source
  --replay-speed X       replay speed factor (1 = real time, 0 = flat out)
  --replay-skip-malformed  skip and count malformed log lines instead of failing
  --sim-floor-plan FILE  simulate a robot touring this floor plan (grey >= 250
                         free, 0.05 m/px) instead of the built-in flat
  --sim-speed X          simulation speed factor (1 = real time, 0 = flat out)
  --sim-photos DIR       texture the simulated camera's world with the real-data
                         photographs in DIR (e.g. ../shared/data/objects)
  --no-sim               no simulator: without --replay there is no source

Sensor source: --replay FILE if given; otherwise the built-in simulator
(a robot exploring a small flat), unless --no-sim.
  --check-config         validate the configuration, print it, exit
  --print-default-config print the configuration with every default, exit
  --version              print the version, exit
  --help                 this text

Signals: SIGTERM/SIGINT stop accepting calls, finish those in flight, flush
and exit 0. Once serving it prints one line to stdout:
  seekmapd: listening grpc=ADDR rest=ADDR
)";

struct Args {
  std::string config_path = seekmap::config::kDefaultConfigPath;
  bool config_explicit = false;
  bool check_config = false;
  FlagOverrides overrides;
};

// Returns 0 on success, or the exit code (2 = usage error, -1 = exit 0 now).
int ParseArgs(int argc, char** argv, Args* args) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    std::string value;
    bool has_value = false;
    if (const size_t eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      has_value = true;
    }
    const auto need = [&](const char* flag) -> bool {
      if (has_value) return true;
      if (i + 1 >= argc) {
        std::cerr << "seekmapd: " << flag << " needs a value (see --help)\n";
        return false;
      }
      value = argv[++i];
      return true;
    };
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return -1;
    } else if (arg == "--version") {
      std::cout << "seekmapd " << SEEKMAP_VERSION << "\n";
      return -1;
    } else if (arg == "--print-default-config") {
      std::cout << "# seekmapd.conf with every default (protobuf text format,\n"
                   "# message seekmap.v1.DaemonConfig; see proto/seekmap/v1/daemon_config.proto)\n"
                << seekmap::config::DefaultConfigText();
      return -1;
    } else if (arg == "--check-config") {
      args->check_config = true;
    } else if (arg == "--config") {
      if (!need("--config")) return 2;
      args->config_path = value;
      args->config_explicit = true;
    } else if (arg == "--state-dir") {
      if (!need("--state-dir")) return 2;
      args->overrides.state_dir = value;
    } else if (arg == "--listen") {
      if (!need("--listen")) return 2;
      args->overrides.listen = value;
    } else if (arg == "--rest-listen") {
      if (!need("--rest-listen")) return 2;
      args->overrides.rest_listen = value;
    } else if (arg == "--replay") {
      if (!need("--replay")) return 2;
      args->overrides.replay_file = value;
    } else if (arg == "--replay-speed") {
      if (!need("--replay-speed")) return 2;
      double speed = 0;
      const char* end = value.data() + value.size();
      auto [ptr, ec] = std::from_chars(value.data(), end, speed);
      if (ec != std::errc() || ptr != end) {
        std::cerr << "seekmapd: --replay-speed: '" << value << "' is not a number\n";
        return 2;
      }
      args->overrides.replay_speed = speed;
    } else if (arg == "--replay-skip-malformed") {
      args->overrides.replay_skip_malformed = true;
    } else if (arg == "--no-sim") {
      args->overrides.no_sim = true;
    } else if (arg == "--sim-floor-plan") {
      if (!need("--sim-floor-plan")) return 2;
      args->overrides.sim_floor_plan = value;
    } else if (arg == "--sim-photos") {
      if (!need("--sim-photos")) return 2;
      args->overrides.sim_photos = value;
    } else if (arg == "--sim-speed") {
      if (!need("--sim-speed")) return 2;
      double speed = 0;
      const char* end = value.data() + value.size();
      auto [ptr, ec] = std::from_chars(value.data(), end, speed);
      if (ec != std::errc() || ptr != end) {
        std::cerr << "seekmapd: --sim-speed: '" << value << "' is not a number\n";
        return 2;
      }
      args->overrides.sim_speed = speed;
    } else {
      std::cerr << "seekmapd: unknown option '" << argv[i] << "' (see --help)\n";
      return 2;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Before any thread starts: freed image and scan buffers stay in the heap
  // for reuse instead of page-faulting back in on every frame.
  const bool heap_policy = seekmap::KeepFreedMemory();
  Args args;
  if (const int rc = ParseArgs(argc, argv, &args); rc != 0) return rc < 0 ? 0 : rc;
  if (!heap_policy) LogError("could not set the heap policy (mallopt); continuing without it");

  // A default config path that does not exist is fine (defaults apply);
  // a path the user named must exist.
  const bool must_exist =
      args.config_explicit && args.config_path != seekmap::config::kDefaultConfigPath;
  auto config = seekmap::config::LoadConfig(args.config_path, must_exist, args.overrides);
  if (!config.ok()) {
    LogError(std::string(config.status().message()));
    return 2;
  }
  if (args.check_config) {
    std::cout << "# configuration is valid; effective values:\n"
              << seekmap::config::EffectiveConfigText(*config);
    return 0;
  }

  // Block the stop signals in every thread (threads inherit the mask); the
  // main thread takes them synchronously with sigtimedwait.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  seekmap::daemon::SystemdNotifier notifier;
  auto daemon = seekmap::daemon::Daemon::Create(*config, SEEKMAP_VERSION);
  if (!daemon.ok()) {
    LogError(std::string(daemon.status().message()));
    return 1;
  }
  if (absl::Status started = (*daemon)->Start(); !started.ok()) {
    LogError(std::string(started.message()));
    (*daemon)->Shutdown();
    return 1;
  }
  const std::string rest =
      (*daemon)->rest_port()
          ? absl::StrCat(config->rest_listen().substr(0, config->rest_listen().rfind(':')), ":",
                         (*daemon)->rest_port())
          : std::string("off");
  std::cout << "seekmapd: listening grpc=" << (*daemon)->grpc_address() << " rest=" << rest
            << std::endl;
  LogInfo(absl::StrCat("seekmapd ", SEEKMAP_VERSION, " serving; state in ", config->state_dir(),
                       "; ", (*daemon)->source_summary()));
  notifier.Ready((*daemon)->StatusLine());

  // Main thread: feed the watchdog only while every loop is healthy, keep
  // STATUS= current, wait for a stop signal.
  const auto tick = std::min<std::chrono::microseconds>(
      notifier.watchdog_interval().value_or(std::chrono::seconds(1)), std::chrono::seconds(1));
  bool was_healthy = true;
  while (true) {
    timespec timeout{};
    timeout.tv_sec = static_cast<time_t>(tick.count() / 1000000);
    timeout.tv_nsec = static_cast<long>((tick.count() % 1000000) * 1000);
    const int sig = sigtimedwait(&stop_signals, nullptr, &timeout);
    if (sig == SIGTERM || sig == SIGINT) {
      LogInfo(absl::StrCat("received ", strsignal(sig), "; shutting down"));
      break;
    }
    if (sig == SIGHUP) {
      LogInfo(
          "SIGHUP: configuration reload is not supported; restart the service to apply changes");
      continue;
    }
    const bool healthy = (*daemon)->Healthy();
    if (healthy && notifier.watchdog_interval()) notifier.Watchdog();
    if (healthy != was_healthy) {
      (healthy ? LogInfo : seekmap::runtime::LogWarning)((*daemon)->StatusLine());
      was_healthy = healthy;
    }
    notifier.Status((*daemon)->StatusLine());
  }
  notifier.Stopping();
  const bool clean = (*daemon)->Shutdown();
  LogInfo("stopped");
  if (!clean) {
    // A loop thread is still stuck inside its cycle: leave without running
    // destructors it may be using. The store is already closed.
    std::fflush(stdout);
    std::_Exit(0);
  }
  return 0;
}
