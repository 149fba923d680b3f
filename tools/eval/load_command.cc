#include "tools/eval/load_command.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <latch>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "grpcpp/grpcpp.h"
#include "seekmap/v1/map_service.grpc.pb.h"
#include "seekmap/v1/object_service.grpc.pb.h"
#include "seekmap/v1/robot_service.grpc.pb.h"
#include "seekmap/v1/room_service.grpc.pb.h"
#include "tools/eval/json_writer.h"
#include "tools/eval/latency_stats.h"
#include "tools/eval/spawned_daemon.h"

namespace seekmap::eval {
namespace {

namespace v1 = ::seekmap::v1;
using Clock = std::chrono::steady_clock;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

constexpr char kDefaultServer[] = "127.0.0.1:50051";
constexpr int kMaxClients = 256;
constexpr double kMaxSeconds = 600;
// Deadline of every call, also of the connection wait and of GetStatus.
constexpr std::chrono::seconds kCallDeadline{5};
// Room ids 1..kSeedRooms get a label before the run when they have none.
constexpr uint64_t kSeedRooms = 20;
constexpr int kDaemonStopTimeoutS = 5;

// The RPCs the load can call. SaveMap writes (the active map's state, over
// and over): only against a daemon this tool spawned.
enum class Rpc {
  kGetStatus,
  kListRooms,
  kListMaps,
  kListObjects,
  kGetMap,
  kGetTrajectory,
  kSaveMap
};

struct RpcName {
  Rpc rpc;
  const char* name;
  bool writes;
};

constexpr std::array<RpcName, 7> kRpcNames = {{
    {Rpc::kGetStatus, "GetStatus", false},
    {Rpc::kListRooms, "ListRooms", false},
    {Rpc::kListMaps, "ListMaps", false},
    {Rpc::kListObjects, "ListObjects", false},
    {Rpc::kGetMap, "GetMap", false},
    {Rpc::kGetTrajectory, "GetTrajectory", false},
    {Rpc::kSaveMap, "SaveMap", true},
}};

std::string AllRpcNames() {
  std::string names;
  for (const RpcName& r : kRpcNames) absl::StrAppend(&names, names.empty() ? "" : ", ", r.name);
  return names;
}

const char* NameOf(Rpc rpc) {
  for (const RpcName& r : kRpcNames) {
    if (r.rpc == rpc) return r.name;
  }
  return "?";
}

// Set by SIGINT/SIGTERM; every loop of the run polls it.
// NOLINTNEXTLINE(cppcoreguidelines-avoid-non-const-global-variables): signal handler state.
std::atomic<bool> g_stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "used from a signal handler");

void OnStopSignal(int /*signal*/) { g_stop_requested.store(true, std::memory_order_relaxed); }

bool StopRequested() { return g_stop_requested.load(std::memory_order_relaxed); }

// Installs OnStopSignal for SIGINT and SIGTERM; restores the previous
// handlers when destroyed.
class ScopedStopSignals {
 public:
  ScopedStopSignals() {
    g_stop_requested.store(false);
    struct sigaction action = {};
    action.sa_handler = OnStopSignal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ScopedStopSignals(const ScopedStopSignals&) = delete;
  ScopedStopSignals& operator=(const ScopedStopSignals&) = delete;
  ScopedStopSignals(ScopedStopSignals&&) = delete;
  ScopedStopSignals& operator=(ScopedStopSignals&&) = delete;
  ~ScopedStopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ = {};
  struct sigaction old_term_ = {};
};

// ---------------------------------------------------------------------------
// Command line.

struct LoadOptions {
  std::string server = kDefaultServer;
  bool server_given = false;
  bool spawn_daemon = false;
  // With --spawn-daemon: the seekmapd binaries to load one after another
  // (empty: the one next to this executable).
  std::vector<std::string> daemon_bins;
  // Seconds between the daemon's start and the run.
  double warmup_s = 0;
  std::string replay_file;
  // As given on the command line (passed on verbatim); empty = not given.
  std::string replay_speed;
  int clients = 8;
  double seconds = 10;
  std::vector<Rpc> rpcs = {Rpc::kGetStatus, Rpc::kListRooms};
  bool seed = true;
  bool json = false;
};

template <typename T>
std::optional<T> ParseNumber(const std::string& text) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

std::optional<std::vector<Rpc>> ParseRpcList(const std::string& text, std::string* error) {
  std::vector<Rpc> rpcs;
  std::set<Rpc> seen;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto* const found = std::find_if(kRpcNames.begin(), kRpcNames.end(),
                                           [&](const RpcName& r) { return item == r.name; });
    if (found == kRpcNames.end()) {
      *error = absl::StrCat("--rpcs: unknown RPC '", item, "' (choose from ", AllRpcNames(), ")");
      return std::nullopt;
    }
    if (!seen.insert(found->rpc).second) {
      *error = absl::StrCat("--rpcs: ", item, " is listed twice");
      return std::nullopt;
    }
    rpcs.push_back(found->rpc);
  }
  if (rpcs.empty() || text.back() == ',') {
    *error = "--rpcs: needs a comma-separated list of RPC names";
    return std::nullopt;
  }
  return rpcs;
}

int UsageError(const std::string& message) {
  std::cerr << "seekmap-eval load: " << message << "\n"
            << "Run 'seekmap-eval load --help' for every option.\n";
  return kExitUsage;
}

// Returns 0 when `options` is ready, -1 after printing --help, or kExitUsage
// after reporting the error.
int ParseLoadArgs(int argc, char** argv, LoadOptions* options) {
  bool replay_speed_given = false;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    std::string value;
    bool has_value = false;
    if (const size_t eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      has_value = true;
    }
    const auto need_value = [&]() -> bool {
      if (has_value) return true;
      if (i + 1 >= argc) return false;
      value = argv[++i];
      return true;
    };
    const auto no_value = [&]() { return !has_value; };
    if (arg == "--help" || arg == "-h") {
      std::cout << LoadUsage();
      return -1;
    } else if (arg == "--server") {
      if (!need_value()) return UsageError("--server needs a value");
      if (value.empty()) return UsageError("--server: empty address");
      options->server = value;
      options->server_given = true;
    } else if (arg == "--spawn-daemon") {
      if (!no_value()) return UsageError("--spawn-daemon takes no value");
      options->spawn_daemon = true;
    } else if (arg == "--daemon-bin") {
      if (!need_value()) return UsageError("--daemon-bin needs a value");
      if (value.empty()) return UsageError("--daemon-bin: empty path");
      options->daemon_bins.push_back(value);
      options->spawn_daemon = true;
    } else if (arg == "--warmup") {
      if (!need_value()) return UsageError("--warmup needs a value");
      const auto warmup = ParseNumber<double>(value);
      if (!warmup || !(*warmup >= 0 && *warmup <= kMaxSeconds)) {
        return UsageError(
            absl::StrCat("--warmup: '", value, "' is not a number in [0, ", kMaxSeconds, "]"));
      }
      options->warmup_s = *warmup;
    } else if (arg == "--replay") {
      if (!need_value()) return UsageError("--replay needs a value");
      if (value.empty()) return UsageError("--replay: empty file name");
      options->replay_file = value;
    } else if (arg == "--replay-speed") {
      if (!need_value()) return UsageError("--replay-speed needs a value");
      const auto speed = ParseNumber<double>(value);
      if (!speed || !(*speed >= 0 && *speed <= 1000)) {
        return UsageError(absl::StrCat("--replay-speed: '", value, "' is not a number in 0..1000"));
      }
      options->replay_speed = value;
      replay_speed_given = true;
    } else if (arg == "--clients") {
      if (!need_value()) return UsageError("--clients needs a value");
      const auto clients = ParseNumber<int>(value);
      if (!clients || *clients < 1 || *clients > kMaxClients) {
        return UsageError(
            absl::StrCat("--clients: '", value, "' is not an integer in 1..", kMaxClients));
      }
      options->clients = *clients;
    } else if (arg == "--seconds") {
      if (!need_value()) return UsageError("--seconds needs a value");
      const auto seconds = ParseNumber<double>(value);
      if (!seconds || !(*seconds > 0 && *seconds <= kMaxSeconds)) {
        return UsageError(
            absl::StrCat("--seconds: '", value, "' is not a number in (0, ", kMaxSeconds, "]"));
      }
      options->seconds = *seconds;
    } else if (arg == "--rpcs") {
      if (!need_value()) return UsageError("--rpcs needs a value");
      std::string error;
      auto rpcs = ParseRpcList(value, &error);
      if (!rpcs) return UsageError(error);
      options->rpcs = *std::move(rpcs);
    } else if (arg == "--no-seed") {
      if (!no_value()) return UsageError("--no-seed takes no value");
      options->seed = false;
    } else if (arg == "--json") {
      if (!no_value()) return UsageError("--json takes no value");
      options->json = true;
    } else {
      return UsageError(absl::StrCat("unknown argument '", arg, "'"));
    }
  }
  if (options->spawn_daemon && options->server_given) {
    return UsageError("--server and --spawn-daemon exclude each other");
  }
  if (!options->spawn_daemon && !options->replay_file.empty()) {
    return UsageError("--replay needs --spawn-daemon");
  }
  if (replay_speed_given && options->replay_file.empty()) {
    return UsageError("--replay-speed needs --replay");
  }
  for (const Rpc rpc : options->rpcs) {
    const auto* r = std::find_if(kRpcNames.begin(), kRpcNames.end(),
                                 [rpc](const RpcName& n) { return n.rpc == rpc; });
    if (r->writes && !options->spawn_daemon) {
      return UsageError(absl::StrCat("--rpcs: ", r->name,
                                     " writes; it needs a daemon of this tool's (--spawn-daemon)"));
    }
  }
  if (options->warmup_s > 0 && !options->spawn_daemon) {
    return UsageError("--warmup needs --spawn-daemon");
  }
  return 0;
}

// ---------------------------------------------------------------------------
// Clients.

// One channel per client. A distinct argument set and a local subchannel
// pool make gRPC open a TCP connection per channel instead of sharing one
// among channels to the same address.
std::shared_ptr<grpc::Channel> MakeChannel(const std::string& address, int client_id) {
  grpc::ChannelArguments args;
  args.SetInt("seekmap.client", client_id);
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
}

std::chrono::system_clock::time_point CallDeadline() {
  return std::chrono::system_clock::now() + kCallDeadline;
}

struct Stubs {
  explicit Stubs(const std::shared_ptr<grpc::Channel>& channel)
      : robot(v1::RobotService::NewStub(channel)),
        rooms(v1::RoomService::NewStub(channel)),
        maps(v1::MapService::NewStub(channel)),
        objects(v1::ObjectService::NewStub(channel)) {}
  std::unique_ptr<v1::RobotService::Stub> robot;
  std::unique_ptr<v1::RoomService::Stub> rooms;
  std::unique_ptr<v1::MapService::Stub> maps;
  std::unique_ptr<v1::ObjectService::Stub> objects;
};

// One call, parsed response included, as a client would make it.
grpc::Status Call(const Stubs& stubs, Rpc rpc) {
  grpc::ClientContext context;
  context.set_deadline(CallDeadline());
  switch (rpc) {
    case Rpc::kGetStatus: {
      v1::GetStatusResponse response;
      return stubs.robot->GetStatus(&context, v1::GetStatusRequest(), &response);
    }
    case Rpc::kListRooms: {
      v1::ListRoomsResponse response;
      return stubs.rooms->ListRooms(&context, v1::ListRoomsRequest(), &response);
    }
    case Rpc::kListMaps: {
      v1::ListMapsResponse response;
      return stubs.maps->ListMaps(&context, v1::ListMapsRequest(), &response);
    }
    case Rpc::kListObjects: {
      v1::ListObjectsResponse response;
      return stubs.objects->ListObjects(&context, v1::ListObjectsRequest(), &response);
    }
    case Rpc::kGetMap: {
      v1::GetMapResponse response;
      return stubs.maps->GetMap(&context, v1::GetMapRequest(), &response);
    }
    case Rpc::kGetTrajectory: {
      v1::GetTrajectoryResponse response;
      return stubs.maps->GetTrajectory(&context, v1::GetTrajectoryRequest(), &response);
    }
    case Rpc::kSaveMap: {
      v1::MapInfo response;
      return stubs.maps->SaveMap(&context, v1::SaveMapRequest(), &response);
    }
  }
  return {grpc::StatusCode::INTERNAL, "unknown rpc"};
}

absl::StatusOr<v1::GetStatusResponse> FetchStatus(const Stubs& stubs) {
  grpc::ClientContext context;
  context.set_deadline(CallDeadline());
  v1::GetStatusResponse status;
  const grpc::Status s = stubs.robot->GetStatus(&context, v1::GetStatusRequest(), &status);
  if (!s.ok()) {
    return absl::UnavailableError(absl::StrCat("GetStatus: ", s.error_message()));
  }
  return status;
}

const char* CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return "OK";
    case grpc::StatusCode::CANCELLED:
      return "CANCELLED";
    case grpc::StatusCode::UNKNOWN:
      return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS:
      return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED:
      return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED:
      return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE:
      return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED:
      return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL:
      return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS:
      return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "UNAUTHENTICATED";
    default:
      return "UNRECOGNIZED";
  }
}

// Labels room ids 1..kSeedRooms that have no label, so ListRooms has rows
// to return. Never changes an existing label. Problems are warnings: the
// load run does not depend on them.
void SeedRoomLabels(const Stubs& stubs) {
  std::set<uint64_t> labelled;
  {
    grpc::ClientContext context;
    context.set_deadline(CallDeadline());
    v1::ListRoomsResponse rooms;
    const grpc::Status s = stubs.rooms->ListRooms(&context, v1::ListRoomsRequest(), &rooms);
    if (!s.ok()) {
      std::cerr << "load: warning: ListRooms before seeding failed: " << CodeName(s.error_code())
                << ": " << s.error_message() << "; not seeding room labels\n";
      return;
    }
    for (const v1::Room& room : rooms.rooms()) {
      if (!room.label().empty()) labelled.insert(room.room_id());
    }
  }
  int added = 0;
  for (uint64_t id = 1; id <= kSeedRooms; ++id) {
    if (labelled.contains(id)) continue;
    grpc::ClientContext context;
    context.set_deadline(CallDeadline());
    v1::LabelRoomRequest request;
    request.set_room_id(id);
    request.set_name(absl::StrCat("load-room-", id));
    v1::Room room;
    const grpc::Status s = stubs.rooms->LabelRoom(&context, request, &room);
    if (s.error_code() == grpc::StatusCode::ALREADY_EXISTS) continue;  // Name used elsewhere.
    if (!s.ok()) {
      std::cerr << "load: warning: LabelRoom " << id << " failed: " << CodeName(s.error_code())
                << ": " << s.error_message() << "; seeding stopped\n";
      break;
    }
    ++added;
  }
  std::cerr << "load: room ids 1.." << kSeedRooms << ": " << labelled.size()
            << " already labelled, " << added << " labelled now\n";
}

// What one client recorded for one RPC. Owned by its client thread during
// the run, read by the main thread after the join.
struct RpcRecord {
  // Latency of each successful call, microseconds.
  std::vector<int64_t> latencies_us;
  uint64_t errors = 0;
  std::map<grpc::StatusCode, uint64_t> error_codes;
  std::string first_error;
};

struct ClientState {
  std::shared_ptr<grpc::Channel> channel;
  // Indexed like LoadOptions::rpcs.
  std::vector<RpcRecord> records;
  // Calls completed so far (ok or not); read by the progress line.
  std::atomic<uint64_t> calls{0};
};

// Calls `rpcs` round-robin, starting at rpcs[first], from the release of
// `start` until `end` (a call in flight at `end` completes) or a stop signal.
void RunClient(const std::vector<Rpc>& rpcs, size_t first, std::latch& start,
               const Clock::time_point& end, ClientState& state) {
  const Stubs stubs(state.channel);
  state.records.assign(rpcs.size(), RpcRecord());
  size_t next = first % rpcs.size();
  start.wait();
  while (Clock::now() < end && !StopRequested()) {
    const Clock::time_point t0 = Clock::now();
    const grpc::Status s = Call(stubs, rpcs[next]);
    const Clock::time_point t1 = Clock::now();
    RpcRecord& record = state.records[next];
    if (s.ok()) {
      record.latencies_us.push_back(
          std::chrono::duration_cast<std::chrono::microseconds>(t1 - t0).count());
    } else {
      ++record.errors;
      ++record.error_codes[s.error_code()];
      if (record.first_error.empty()) {
        record.first_error = absl::StrCat(CodeName(s.error_code()), ": ", s.error_message());
      }
    }
    state.calls.fetch_add(1, std::memory_order_relaxed);
    next = (next + 1) % rpcs.size();
  }
}

// ---------------------------------------------------------------------------
// Report.

struct RpcResult {
  std::string name;
  uint64_t calls = 0;
  uint64_t errors = 0;
  double throughput_per_s = 0;
  std::optional<LatencySummary> latency;
  std::map<grpc::StatusCode, uint64_t> error_codes;
  std::string first_error;
};

struct LoopResult {
  std::string name;
  uint64_t period_us = 0;
  uint64_t cycles_during = 0;
  uint64_t misses_during = 0;
  uint64_t max_latency_us = 0;
  uint64_t last_latency_us = 0;
  bool healthy = false;
};

struct Report {
  std::string server;
  bool spawned = false;
  // The binary spawned ("" = the seekmapd next to this executable).
  std::string daemon_binary;
  std::string replay_file;
  std::string replay_speed;
  std::string daemon_version;
  std::string daemon_exit;
  int clients = 0;
  double seconds = 0;
  double elapsed_s = 0;
  bool interrupted = false;
  std::vector<RpcResult> rpcs;
  RpcResult all;
  // Empty when the GetStatus after the run failed.
  std::vector<LoopResult> loops;
  std::optional<v1::SourceStatus> source;
  uint64_t laser_scans_during = 0;
  std::string status_error;
};

uint64_t Delta(uint64_t after, uint64_t before) { return after >= before ? after - before : after; }

std::vector<LoopResult> LoopResults(const v1::GetStatusResponse& before,
                                    const v1::GetStatusResponse& after) {
  std::vector<LoopResult> loops;
  for (const v1::LoopStatus& a : after.loops()) {
    const auto b = std::find_if(before.loops().begin(), before.loops().end(),
                                [&](const v1::LoopStatus& l) { return l.name() == a.name(); });
    const bool had = b != before.loops().end();
    LoopResult r;
    r.name = a.name();
    r.period_us = a.period_us();
    r.cycles_during = Delta(a.cycles(), had ? b->cycles() : 0);
    r.misses_during = Delta(a.deadline_misses(), had ? b->deadline_misses() : 0);
    r.max_latency_us = a.max_latency_us();
    r.last_latency_us = a.last_latency_us();
    r.healthy = a.healthy();
    loops.push_back(r);
  }
  return loops;
}

std::string SourceStateName(v1::SourceState state) {
  std::string name = v1::SourceState_Name(state);
  constexpr std::string_view kPrefix = "SOURCE_STATE_";
  if (name.starts_with(kPrefix)) name = name.substr(kPrefix.size());
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return name.empty() ? "unknown" : name;
}

std::string Ms(int64_t us) { return absl::StrFormat("%.3f", static_cast<double>(us) / 1000.0); }

std::string RpcNamesJoined(const std::vector<Rpc>& rpcs) {
  std::string joined;
  for (const Rpc rpc : rpcs) absl::StrAppend(&joined, joined.empty() ? "" : ",", NameOf(rpc));
  return joined;
}

void PrintRpcRow(const RpcResult& r) {
  const auto col = [&](int64_t LatencySummary::*field) {
    return r.latency ? Ms((*r.latency).*field) : std::string("-");
  };
  std::cout << absl::StrFormat("%-12s %10d %8d %11.1f %9s %9s %9s %9s\n", r.name, r.calls, r.errors,
                               r.throughput_per_s, col(&LatencySummary::p50_us),
                               col(&LatencySummary::p90_us), col(&LatencySummary::p99_us),
                               col(&LatencySummary::max_us));
}

void PrintText(const Report& report, const std::vector<Rpc>& rpcs) {
  std::cout << absl::StrFormat(
      "seekmap-eval load: %d clients x %s for %g s (measured %.3f s%s), server %s\n",
      report.clients, RpcNamesJoined(rpcs), report.seconds, report.elapsed_s,
      report.interrupted ? ", INTERRUPTED" : "", report.server);
  std::string daemon = report.daemon_version.empty()
                           ? "seekmapd (version unknown)"
                           : absl::StrCat("seekmapd ", report.daemon_version);
  if (report.spawned) {
    absl::StrAppend(
        &daemon, ", spawned by seekmap-eval",
        report.daemon_binary.empty() ? "" : absl::StrCat(" from ", report.daemon_binary));
    if (!report.replay_file.empty()) {
      absl::StrAppend(&daemon, ", replay ", report.replay_file, " at ",
                      report.replay_speed.empty() ? "default" : report.replay_speed, "x");
    } else {
      absl::StrAppend(&daemon, ", no replay");
    }
    if (!report.daemon_exit.empty()) absl::StrAppend(&daemon, "; stopped: ", report.daemon_exit);
  }
  std::cout << "daemon: " << daemon << "\n\n";

  std::cout << absl::StrFormat("%-12s %10s %8s %11s %9s %9s %9s %9s\n", "rpc", "calls", "errors",
                               "calls/s", "p50 ms", "p90 ms", "p99 ms", "max ms");
  for (const RpcResult& r : report.rpcs) PrintRpcRow(r);
  if (report.rpcs.size() > 1) PrintRpcRow(report.all);
  std::cout << "(latency of successful calls; calls = ok + errors; nearest-rank percentiles)\n";

  bool any_errors = false;
  for (const RpcResult& r : report.rpcs) {
    if (r.errors == 0) continue;
    if (!any_errors) std::cout << "\nerrors:\n";
    any_errors = true;
    std::string codes;
    for (const auto& [code, n] : r.error_codes) {
      absl::StrAppend(&codes, codes.empty() ? "" : ", ", n, " ", CodeName(code));
    }
    std::cout << "  " << r.name << ": " << codes << " (first: " << r.first_error << ")\n";
  }

  std::cout << "\n";
  if (!report.status_error.empty()) {
    std::cout << "real-time loops: unknown (" << report.status_error << ")\n";
    return;
  }
  std::cout << "real-time loops (cycles and deadline misses during the run; latency at the end):\n";
  std::cout << absl::StrFormat("%-16s %10s %9s %8s %15s %16s %8s\n", "loop", "period ms", "cycles",
                               "misses", "max latency ms", "last latency ms", "healthy");
  for (const LoopResult& l : report.loops) {
    std::cout << absl::StrFormat(
        "%-16s %10s %9d %8d %15s %16s %8s\n", l.name, Ms(static_cast<int64_t>(l.period_us)),
        l.cycles_during, l.misses_during, Ms(static_cast<int64_t>(l.max_latency_us)),
        Ms(static_cast<int64_t>(l.last_latency_us)), l.healthy ? "yes" : "NO");
  }
  std::cout << "(max latency: largest since the daemon started)\n";
  if (report.source) {
    const v1::SourceStatus& s = *report.source;
    std::cout << absl::StrFormat(
        "\nsource: %s, %s, progress %.1f %%, laser scans %d (%d during the run)%s\n",
        s.kind().empty() ? "none" : s.kind(), SourceStateName(s.state()), s.progress() * 100.0,
        s.laser_scans(), report.laser_scans_during,
        s.error().empty() ? "" : absl::StrCat("; error: ", s.error()));
  }
}

void WriteRpcJson(JsonWriter& j, const RpcResult& r) {
  j.BeginObject();
  j.Key("name");
  j.String(r.name);
  j.Key("calls");
  j.Uint(r.calls);
  j.Key("errors");
  j.Uint(r.errors);
  j.Key("throughput_per_s");
  j.Fixed(r.throughput_per_s, 1);
  const auto ms = [&](const char* key, int64_t LatencySummary::*field) {
    j.Key(key);
    if (r.latency) {
      j.Fixed(static_cast<double>((*r.latency).*field) / 1000.0, 3);
    } else {
      j.Null();
    }
  };
  ms("p50_ms", &LatencySummary::p50_us);
  ms("p90_ms", &LatencySummary::p90_us);
  ms("p99_ms", &LatencySummary::p99_us);
  ms("max_ms", &LatencySummary::max_us);
  j.Key("error_codes");
  j.BeginObject();
  for (const auto& [code, n] : r.error_codes) {
    j.Key(CodeName(code));
    j.Uint(n);
  }
  j.EndObject();
  if (!r.first_error.empty()) {
    j.Key("first_error");
    j.String(r.first_error);
  }
  j.EndObject();
}

void PrintJson(const Report& report, const std::vector<Rpc>& rpcs) {
  JsonWriter j;
  j.BeginObject();
  j.Key("server");
  j.String(report.server);
  j.Key("daemon_version");
  j.String(report.daemon_version);
  j.Key("spawned");
  j.Bool(report.spawned);
  if (report.spawned) {
    j.Key("replay_file");
    j.String(report.replay_file);
    j.Key("replay_speed");
    j.String(report.replay_speed);
    j.Key("daemon_exit");
    j.String(report.daemon_exit);
  }
  j.Key("clients");
  j.Int(report.clients);
  j.Key("rpc_mix");
  j.String(RpcNamesJoined(rpcs));
  j.Key("seconds");
  j.Fixed(report.seconds, 3);
  j.Key("elapsed_s");
  j.Fixed(report.elapsed_s, 3);
  j.Key("interrupted");
  j.Bool(report.interrupted);
  j.Key("rpcs");
  j.BeginArray();
  for (const RpcResult& r : report.rpcs) WriteRpcJson(j, r);
  j.EndArray();
  j.Key("all");
  WriteRpcJson(j, report.all);
  if (!report.status_error.empty()) {
    j.Key("status_error");
    j.String(report.status_error);
  } else {
    j.Key("loops");
    j.BeginArray();
    for (const LoopResult& l : report.loops) {
      j.BeginObject();
      j.Key("name");
      j.String(l.name);
      j.Key("period_us");
      j.Uint(l.period_us);
      j.Key("cycles_during_run");
      j.Uint(l.cycles_during);
      j.Key("deadline_misses_during_run");
      j.Uint(l.misses_during);
      j.Key("max_latency_us");
      j.Uint(l.max_latency_us);
      j.Key("last_latency_us");
      j.Uint(l.last_latency_us);
      j.Key("healthy");
      j.Bool(l.healthy);
      j.EndObject();
    }
    j.EndArray();
  }
  if (report.source) {
    const v1::SourceStatus& s = *report.source;
    j.Key("source");
    j.BeginObject();
    j.Key("kind");
    j.String(s.kind().empty() ? "none" : s.kind());
    j.Key("state");
    j.String(SourceStateName(s.state()));
    j.Key("progress_percent");
    j.Fixed(s.progress() * 100.0, 1);
    j.Key("laser_scans");
    j.Uint(s.laser_scans());
    j.Key("laser_scans_during_run");
    j.Uint(report.laser_scans_during);
    j.Key("error");
    j.String(s.error());
    j.EndObject();
  }
  j.EndObject();
  std::cout << j.str() << "\n";
}

RpcResult MakeRpcResult(std::string name, const std::vector<const RpcRecord*>& records,
                        double elapsed_s) {
  RpcResult r;
  r.name = std::move(name);
  std::vector<int64_t> latencies;
  size_t total = 0;
  for (const RpcRecord* rec : records) total += rec->latencies_us.size();
  latencies.reserve(total);
  for (const RpcRecord* rec : records) {
    latencies.insert(latencies.end(), rec->latencies_us.begin(), rec->latencies_us.end());
    r.errors += rec->errors;
    for (const auto& [code, n] : rec->error_codes) r.error_codes[code] += n;
    if (r.first_error.empty()) r.first_error = rec->first_error;
  }
  r.calls = latencies.size() + r.errors;
  r.throughput_per_s = elapsed_s > 0 ? static_cast<double>(r.calls) / elapsed_s : 0;
  r.latency = Summarize(std::move(latencies));
  return r;
}

}  // namespace

std::string LoadUsage() {
  return absl::StrFormat(
      R"(usage: seekmap-eval load [--server ADDR | --spawn-daemon [--replay FILE] [--replay-speed X]]
                         [--daemon-bin SEEKMAPD]... [--warmup S]
                         [--clients N] [--seconds S] [--rpcs RPC,...] [--no-seed] [--json]

Load test of seekmapd's gRPC API. N client threads, each on its own channel
and TCP connection, call the listed RPCs round-robin for S seconds, each call
with a %d s deadline. GetStatus before and after the run shows what the
daemon's real-time loops did meanwhile.

Target (one of):
  --server ADDR       seekmapd to load, HOST:PORT or unix:/path
                      (default %s)
  --spawn-daemon      start the seekmapd next to this executable on
                      127.0.0.1 port 0 with a fresh temporary state directory
                      (under $TMPDIR, else /tmp); at the end it is stopped
                      (SIGTERM, SIGKILL after %d s) and the directory removed
  --replay FILE       with --spawn-daemon: replay this CARMEN log (.clf)
  --replay-speed X    with --replay: speed factor 0..1000 (daemon default 1)
  --daemon-bin PATH   spawn this seekmapd instead (implies --spawn-daemon);
                      given more than once, the same load runs against each
                      binary in turn (e.g. two commits' builds) and a
                      comparison of the loops' maximum cycle time, deadline
                      misses and each RPC's p99 follows, with the ratio of
                      the last binary's maximum cycle to the first's
  --warmup S          with a spawned daemon: wait S seconds after it is up
                      before the run (a replay builds a map to load)

Load:
  --clients N         client threads, 1..%d (default 8)
  --seconds S         duration in seconds, > 0 and <= %g (default 10)
  --rpcs LIST         comma-separated RPCs, called round-robin (default
                      GetStatus,ListRooms); any of GetStatus, ListRooms,
                      ListMaps, ListObjects, GetMap, GetTrajectory, and
                      SaveMap, which writes the active map and so needs a
                      spawned daemon
  --no-seed           do not label rooms before the run
  --json              print the report as one JSON object instead of tables

Before the run, room ids 1..%d without a label get one ("load-room-ID") so
ListRooms returns data; existing labels are never changed.

Report (stdout): per RPC the calls completed (ok + errors), errors,
throughput (calls / measured duration) and the p50, p90, p99 and max latency
in ms of the successful calls, timed per call with steady_clock in
microseconds. Percentiles are exact nearest-rank over all samples: pP is the
smallest sample such that at least P %% of the samples are <= it. Per
real-time loop: cycles and deadline misses during the run (after - before),
max latency since daemon start and last latency. Source: kind, state,
progress, laser scans. Progress goes to stderr once per second.

Exit status: 0 the run completed without RPC errors; 1 RPC errors (report
still printed), connection or daemon start failure, or interrupted; 2 usage
error.
)",
      static_cast<int>(kCallDeadline.count()), kDefaultServer, kDaemonStopTimeoutS, kMaxClients,
      kMaxSeconds, static_cast<int>(kSeedRooms));
}

namespace {

// One load run against options.server, or against `binary` spawned for it.
// Fills `report`; returns the exit status of the run.
int RunOnce(LoadOptions options, const std::string& binary, Report* report) {
  // Fork before any gRPC object exists in this run (gRPC starts threads;
  // the channels of an earlier run are gone).
  std::unique_ptr<SpawnedDaemon> daemon;
  if (options.spawn_daemon) {
    std::vector<std::string> args;
    if (!options.replay_file.empty()) {
      args.insert(args.end(), {"--replay", options.replay_file});
      if (!options.replay_speed.empty()) {
        args.insert(args.end(), {"--replay-speed", options.replay_speed});
      }
    }
    auto started = SpawnedDaemon::Start(binary, args, StopRequested);
    if (!started.ok()) {
      std::cerr << "seekmap-eval load: " << std::string(started.status().message()) << "\n";
      return kExitFailure;
    }
    daemon = *std::move(started);
    options.server = daemon->grpc_address();
    std::cerr << "load: started " << (binary.empty() ? "seekmapd" : binary) << " (pid "
              << daemon->pid() << ") at " << options.server << ", state in " << daemon->state_dir()
              << "\n";
  }
  // Stops the daemon on every return path (its destructor does too, but
  // this keeps the order: clients gone first).
  const auto fail = [&](const std::string& message) {
    std::cerr << "seekmap-eval load: " << message << "\n";
    if (daemon) daemon->Stop();
    return kExitFailure;
  };

  const auto control_channel = MakeChannel(options.server, 0);
  if (!control_channel->WaitForConnected(CallDeadline())) {
    return fail(absl::StrCat("cannot connect to ", options.server, " within ",
                             kCallDeadline.count(), " s"));
  }
  const Stubs control(control_channel);
  if (options.seed) SeedRoomLabels(control);
  if (options.warmup_s > 0) {
    std::cerr << "load: warming up for " << options.warmup_s << " s\n";
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(options.warmup_s));
    while (Clock::now() < until && !StopRequested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }

  std::vector<ClientState> clients(static_cast<size_t>(options.clients));
  for (size_t i = 0; i < clients.size(); ++i) {
    clients[i].channel = MakeChannel(options.server, static_cast<int>(i) + 1);
    if (!clients[i].channel->WaitForConnected(CallDeadline())) {
      return fail(absl::StrCat("client ", i + 1, ": cannot connect to ", options.server));
    }
  }

  auto before = FetchStatus(control);
  if (!before.ok()) return fail(std::string(before.status().message()));

  std::latch start(1);
  Clock::time_point end;  // Written before start.count_down(), read after start.wait().
  std::vector<std::thread> threads;
  threads.reserve(clients.size());
  for (size_t i = 0; i < clients.size(); ++i) {
    threads.emplace_back(RunClient, std::cref(options.rpcs), i, std::ref(start), std::cref(end),
                         std::ref(clients[i]));
  }
  const auto duration =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.seconds));
  const Clock::time_point begin = Clock::now();
  end = begin + duration;
  start.count_down();

  // Progress once per second, until the end or a stop signal.
  for (int second = 1; !StopRequested(); ++second) {
    const Clock::time_point tick = std::min(begin + std::chrono::seconds(second), end);
    while (Clock::now() < tick && !StopRequested()) {
      std::this_thread::sleep_for(
          std::min<Clock::duration>(tick - Clock::now(), std::chrono::milliseconds(50)));
    }
    if (StopRequested()) break;
    uint64_t calls = 0;
    for (const ClientState& c : clients) calls += c.calls.load(std::memory_order_relaxed);
    const double at_s = std::chrono::duration<double>(tick - begin).count();
    std::cerr << absl::StrFormat("load: %g/%g s, %d calls\n", at_s, options.seconds, calls);
    if (tick >= end) break;
  }
  for (std::thread& t : threads) t.join();
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - begin).count();
  const bool interrupted = StopRequested();
  if (interrupted) std::cerr << absl::StrFormat("load: interrupted after %.3f s\n", elapsed_s);

  report->server = options.server;
  report->spawned = options.spawn_daemon;
  report->daemon_binary = binary;
  report->replay_file = options.replay_file;
  report->replay_speed = options.replay_speed;
  report->clients = options.clients;
  report->seconds = options.seconds;
  report->elapsed_s = elapsed_s;
  report->interrupted = interrupted;

  auto after = FetchStatus(control);
  if (after.ok()) {
    report->daemon_version = after->version();
    report->loops = LoopResults(*before, *after);
    report->source = after->source();
    report->laser_scans_during =
        Delta(after->source().laser_scans(), before->source().laser_scans());
  } else {
    report->daemon_version = before->version();
    report->status_error = std::string(after.status().message());
  }
  if (daemon) report->daemon_exit = daemon->Stop();

  std::vector<const RpcRecord*> all_records;
  bool any_errors = false;
  for (size_t k = 0; k < options.rpcs.size(); ++k) {
    std::vector<const RpcRecord*> records;
    records.reserve(clients.size());
    for (const ClientState& c : clients) records.push_back(&c.records[k]);
    all_records.insert(all_records.end(), records.begin(), records.end());
    report->rpcs.push_back(MakeRpcResult(NameOf(options.rpcs[k]), records, elapsed_s));
    any_errors = any_errors || report->rpcs.back().errors > 0;
  }
  report->all = MakeRpcResult("all", all_records, elapsed_s);
  if (any_errors || interrupted || !report->status_error.empty()) return kExitFailure;
  return kExitOk;
}

const LoopResult* FindLoop(const Report& report, const std::string& name) {
  for (const LoopResult& l : report.loops) {
    if (l.name == name) return &l;
  }
  return nullptr;
}

// The runs of several binaries side by side: each real-time loop's maximum
// cycle time and deadline misses, and each RPC's p99, with the ratio of the
// last run to the first.
void PrintComparison(const std::vector<Report>& reports) {
  std::cout << "\ncomparison (same load, one binary after the other):\n";
  for (size_t i = 0; i < reports.size(); ++i) {
    std::cout << absl::StrFormat("  [%d] %s (seekmapd %s)\n", i, reports[i].daemon_binary,
                                 reports[i].daemon_version);
  }
  std::cout << absl::StrFormat("%-16s", "loop");
  for (size_t i = 0; i < reports.size(); ++i) {
    std::cout << absl::StrFormat(" %14s %10s", absl::StrCat("[", i, "] max ms"),
                                 absl::StrCat("[", i, "] miss"));
  }
  std::cout << absl::StrFormat(" %12s\n", "max ratio");
  for (const LoopResult& first : reports.front().loops) {
    std::cout << absl::StrFormat("%-16s", first.name);
    const LoopResult* last = nullptr;
    for (const Report& r : reports) {
      const LoopResult* l = FindLoop(r, first.name);
      last = l;
      if (l == nullptr) {
        std::cout << absl::StrFormat(" %14s %10s", "-", "-");
        continue;
      }
      std::cout << absl::StrFormat(" %14s %10d", Ms(static_cast<int64_t>(l->max_latency_us)),
                                   l->misses_during);
    }
    if (last != nullptr && first.max_latency_us > 0) {
      std::cout << absl::StrFormat(
          " %12.3f\n", static_cast<double>(last->max_latency_us) / first.max_latency_us);
    } else {
      std::cout << absl::StrFormat(" %12s\n", "-");
    }
  }
  std::cout << absl::StrFormat("%-16s", "rpc p99 ms");
  std::cout << "\n";
  for (size_t k = 0; k < reports.front().rpcs.size(); ++k) {
    std::cout << absl::StrFormat("%-16s", reports.front().rpcs[k].name);
    for (const Report& r : reports) {
      const RpcResult& rpc = r.rpcs[k];
      std::cout << absl::StrFormat(" %14s %10d", rpc.latency ? Ms(rpc.latency->p99_us) : "-",
                                   rpc.errors);
    }
    std::cout << "\n";
  }
  std::cout << "(max: the largest cycle since the daemon started, which was spawned for the run; "
               "miss: deadline misses during the run; rpc columns: p99 ms and errors)\n";
}

}  // namespace

int RunLoad(int argc, char** argv) {
  LoadOptions options;
  if (const int rc = ParseLoadArgs(argc, argv, &options); rc != 0) return rc < 0 ? kExitOk : rc;
  const ScopedStopSignals stop_signals;
  std::vector<std::string> binaries = options.daemon_bins;
  if (binaries.empty()) binaries.push_back("");
  std::vector<Report> reports;
  int status = kExitOk;
  for (const std::string& binary : binaries) {
    Report report;
    const int rc = RunOnce(options, binary, &report);
    if (rc != kExitOk) status = rc;
    if (report.server.empty()) return rc;  // the run did not start
    if (options.json) {
      PrintJson(report, options.rpcs);
    } else {
      PrintText(report, options.rpcs);
    }
    std::cout.flush();
    reports.push_back(std::move(report));
    if (StopRequested()) break;
  }
  if (reports.size() > 1 && !options.json) PrintComparison(reports);
  return status;
}

}  // namespace seekmap::eval
