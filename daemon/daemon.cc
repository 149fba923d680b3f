#include "daemon/daemon.h"

#include <chrono>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "daemon/log.h"
#include "drivers/replay/carmen_replay_source.h"
#include "drivers/sim/simulator_source.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/server_builder.h"

namespace seekmap::daemon {
namespace {

using std::chrono::milliseconds;

}  // namespace

Daemon::Daemon(const v1::DaemonConfig& config, std::string version)
    : config_(config), version_(std::move(version)) {}

Daemon::~Daemon() { Shutdown(); }

absl::StatusOr<std::unique_ptr<Daemon>> Daemon::Create(const v1::DaemonConfig& config,
                                                       std::string version) {
  std::unique_ptr<Daemon> d(new Daemon(config, std::move(version)));
  auto store = store::Store::Open(config.state_dir());
  if (!store.ok()) return store.status();
  d->store_ = std::move(*store);

  // The active map's state survives restarts: restore it.
  auto active = d->store_->ActiveMap();
  if (!active.ok()) return active.status();
  MappingState initial;
  auto stored = d->store_->ReadMap(active->name);
  if (!stored.ok()) return stored.status();
  auto parsed = ParseMappingState(stored->first.format_version, stored->second);
  if (parsed.ok()) {
    initial = std::move(*parsed);
  } else {
    LogWarning(absl::StrCat("active map '", active->name, "' not restored (",
                            std::string(parsed.status().message()),
                            "); starting with an empty mapping state"));
  }
  if (auto labels = d->store_->ListRoomLabels(stored->first.id); labels.ok()) {
    std::vector<uint64_t> ids;
    for (const store::RoomLabel& l : *labels) ids.push_back(l.room_id);
    RaiseRoomIdsAboveLabels(ids, &initial);
  }

  std::unique_ptr<sensors::SensorSourceInterface> source;
  if (!config.replay().file().empty()) {
    drivers::CarmenReplayOptions options;
    options.path = config.replay().file();
    options.speed = config.replay().speed();
    options.skip_malformed = config.replay().skip_malformed();
    auto replay = drivers::CarmenReplaySource::Open(options);
    if (!replay.ok()) {
      return absl::Status(replay.status().code(),
                          absl::StrCat("replay.file: ", std::string(replay.status().message())));
    }
    source = std::move(*replay);
  } else if (config.sim().enabled()) {
    drivers::SimulatorOptions options;
    options.floor_plan_path = config.sim().floor_plan();
    options.floor_plan_resolution_m = config.sim().floor_plan_resolution_m();
    options.speed = config.sim().speed();
    options.seed = config.sim().seed();
    auto sim = drivers::SimulatorSource::Create(options);
    if (!sim.ok()) {
      return absl::Status(sim.status().code(),
                          absl::StrCat("sim: ", std::string(sim.status().message())));
    }
    source = std::move(*sim);
  }
  d->intake_ = std::make_unique<SensorIntake>(std::move(source), &d->queue_);
  std::unique_ptr<mapping::MapBuilder> builder;
  // Global SLAM's loop closures and optimisations, or localisation's
  // relocalisation searches.
  d->slam_worker_ = std::make_unique<SerialWorker>("global_slam");
  SerialWorker* worker = d->slam_worker_.get();
  Mapping::BuilderFactory new_builder;
  if (config.slam_enabled()) {
    new_builder = [worker] {
      return mapping::MapBuilder::Create(
          mapping::MapBuilderOptions{},
          [worker](std::function<void()> task) { worker->Schedule(std::move(task)); });
    };
    auto created = new_builder();
    if (!created.ok()) return created.status();
    builder = std::move(*created);
  }
  d->products_worker_ = std::make_unique<SerialWorker>("map_products");
  SerialWorker* products = d->products_worker_.get();
  d->mapping_ = std::make_unique<Mapping>(
      &d->queue_, std::move(initial), std::move(builder),
      [products](std::function<void()> task) { products->Schedule(std::move(task)); },
      [worker](std::function<void()> task) { worker->Schedule(std::move(task)); });
  d->mapping_->SetBuilderFactory(std::move(new_builder));

  SensorIntake* intake = d->intake_.get();
  Mapping* mapping = d->mapping_.get();
  d->loops_.push_back(std::make_unique<PeriodicLoop>(
      "sensor_intake", milliseconds(config.loops().sensor_intake_period_ms()),
      [intake] { intake->Cycle(); }));
  d->loops_.push_back(
      std::make_unique<PeriodicLoop>("mapping", milliseconds(config.loops().mapping_period_ms()),
                                     [mapping] { mapping->Cycle(); }));

  SeekmapApi::Deps deps;
  deps.store = d->store_.get();
  deps.mapping = mapping;
  deps.intake = intake;
  Daemon* self = d.get();
  deps.loops = [self] { return self->LoopStatsNow(); };
  deps.version = d->version_;
  deps.started_steady = std::chrono::steady_clock::now();
  deps.started_wall = std::chrono::system_clock::now();
  deps.command_timeout = milliseconds(config.command_timeout_ms());
  // A stored map must also fit into a response (LoadMap is internal, but
  // export later sends it).
  deps.max_map_bytes = config.max_response_bytes();
  d->api_ = std::make_unique<SeekmapApi>(std::move(deps));
  return d;
}

std::vector<LoopStats> Daemon::LoopStatsNow() const {
  const auto now = std::chrono::steady_clock::now();
  const auto stall = milliseconds(config_.loops().stall_timeout_ms());
  std::vector<LoopStats> out;
  out.reserve(loops_.size());
  for (const auto& loop : loops_) out.push_back(loop->Stats(now, stall));
  return out;
}

std::vector<std::string> Daemon::UnhealthyLoops() const {
  std::vector<std::string> out;
  for (const auto& s : LoopStatsNow()) {
    if (!s.healthy) out.push_back(s.name);
  }
  return out;
}

std::string Daemon::StatusLine() const {
  const auto unhealthy = UnhealthyLoops();
  const auto progress = intake_->Progress();
  std::string source = progress->kind;
  if (progress->kind == "replay" || progress->kind == "sim") {
    absl::StrAppend(&source, " ", static_cast<int>(progress->fraction * 100.0 + 0.5), "%");
    if (progress->state == sensors::SourceState::kFinished) absl::StrAppend(&source, " done");
    if (progress->state == sensors::SourceState::kFailed) absl::StrAppend(&source, " FAILED");
  }
  if (!unhealthy.empty()) {
    return absl::StrCat("UNHEALTHY: loop stalled: ", absl::StrJoin(unhealthy, ", "), "; source ",
                        source);
  }
  return absl::StrCat("serving gRPC ", grpc_address_,
                      rest_port_ ? absl::StrCat(", REST :", rest_port_) : std::string(),
                      "; source ", source, "; scans ", mapping_->Get()->laser_scans);
}

absl::Status Daemon::Start() {
  for (auto& loop : loops_) {
    std::string rt_error;
    loop->Start(static_cast<int>(config_.loops().realtime_priority()), &rt_error);
    if (!rt_error.empty()) {
      LogWarning(
          absl::StrCat("loop ", loop->name(), ": ", rt_error, "; running at normal priority"));
    }
  }

  robot_service_ = std::make_unique<RobotServiceImpl>(api_.get());
  room_service_ = std::make_unique<RoomServiceImpl>(api_.get());
  object_service_ = std::make_unique<ObjectServiceImpl>(api_.get());
  map_service_ = std::make_unique<MapServiceImpl>(api_.get());
  health_service_ = std::make_unique<HealthServiceImpl>(api_.get());

  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int selected_port = 0;
  builder.AddListeningPort(config_.listen(), grpc::InsecureServerCredentials(), &selected_port);
  builder.SetMaxReceiveMessageSize(static_cast<int>(config_.max_request_bytes()));
  builder.SetMaxSendMessageSize(static_cast<int>(config_.max_response_bytes()));
  // The sync server's threads poll their completion queue with this timeout;
  // gRPC's default of 1 s adds up to a second to every shutdown.
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::CQ_TIMEOUT_MSEC, 50);
  builder.RegisterService(robot_service_.get());
  builder.RegisterService(room_service_.get());
  builder.RegisterService(object_service_.get());
  builder.RegisterService(map_service_.get());
  builder.RegisterService(health_service_.get());
  grpc_server_ = builder.BuildAndStart();
  const bool is_unix = config_.listen().rfind("unix:", 0) == 0;
  if (!grpc_server_ || (!is_unix && selected_port == 0)) {
    return absl::UnavailableError(absl::StrCat("listen: cannot serve gRPC on ", config_.listen(),
                                               " (in use or not allowed)"));
  }
  if (is_unix) {
    grpc_address_ = config_.listen();
  } else {
    grpc_address_ =
        absl::StrCat(config_.listen().substr(0, config_.listen().rfind(':')), ":", selected_port);
  }

  if (config_.rest_listen() != "off") {
    RestGateway::Options options;
    options.threads = config_.rest_threads();
    options.max_request_bytes = config_.max_request_bytes();
    rest_ = std::make_unique<RestGateway>(api_.get(), options);
    auto port = rest_->Start(config_.rest_listen());
    if (!port.ok()) return port.status();
    rest_port_ = *port;
  }
  started_ = true;
  return absl::OkStatus();
}

bool Daemon::Shutdown() {
  if (shut_down_) return clean_stop_;
  shut_down_ = true;
  if (api_) api_->SetShuttingDown();
  const auto grace = milliseconds(config_.shutdown_grace_ms());
  // gRPC: stop accepting, wait for in-flight calls up to the grace period,
  // then cancel what is left. REST the same, in parallel.
  std::thread rest_stop([this] {
    if (rest_) rest_->Stop();
  });
  if (grpc_server_) grpc_server_->Shutdown(std::chrono::system_clock::now() + grace);
  rest_stop.join();
  if (grpc_server_) grpc_server_->Wait();
  // Commands nobody will run any more fail instead of hanging.
  if (mapping_) mapping_->commands().Close();
  for (auto it = loops_.rbegin(); it != loops_.rend(); ++it) {
    if (!(*it)->Stop(milliseconds(1000))) {
      LogError(absl::StrCat("loop ", (*it)->name(),
                            " did not stop within 1 s (stuck in its cycle); abandoning it"));
      clean_stop_ = false;
    }
  }
  store_.reset();  // closes SQLite (checkpoints the WAL)
  return clean_stop_;
}

}  // namespace seekmap::daemon
