#include "daemon/app/daemon.h"

#include <chrono>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "daemon/config/config.h"
#include "daemon/config/source_factory.h"
#include "daemon/convert/config.h"
#include "daemon/convert/mapping_state.h"
#include "daemon/runtime/log.h"

namespace seekmap::daemon {

using std::chrono::milliseconds;

Daemon::~Daemon() { Shutdown(); }

absl::StatusOr<std::unique_ptr<Daemon>> Daemon::Create(const v1::DaemonConfig& config,
                                                       std::string version) {
  std::unique_ptr<Daemon> d(new Daemon(config));
  const config::ComponentOptions components = config::ComponentOptionsOf(config);
  auto store = store::Store::Open(config.state_dir());
  if (!store.ok()) return store.status();
  d->store_ = std::move(*store);

  // The active map's state survives restarts: restore it.
  auto active = d->store_->ActiveMap();
  if (!active.ok()) return active.status();
  auto stored = d->store_->ReadMap(active->name);
  if (!stored.ok()) return stored.status();
  runtime::MappingState initial;
  auto parsed =
      convert::ParseMappingState(stored->first.format_version, stored->second, components.navgraph);
  if (parsed.ok()) {
    initial = std::move(*parsed);
  } else {
    runtime::LogWarning(absl::StrCat("active map '", active->name, "' not restored (",
                                     std::string(parsed.status().message()),
                                     "); starting with an empty mapping state"));
  }
  if (auto labels = d->store_->ListRoomLabels(stored->first.id); labels.ok()) {
    std::vector<uint64_t> ids;
    for (const store::RoomLabel& l : *labels) ids.push_back(l.room_id);
    runtime::RaiseRoomIdsAboveLabels(ids, components.navgraph, &initial);
  }

  auto source = config::CreateSource(config);
  if (!source.ok()) return source.status();
  d->source_summary_ = source->summary;
  auto rt = runtime::Runtime::Create(convert::ToRuntimeOptions(config), std::move(source->devices),
                                     std::move(source->tasks), std::move(initial));
  if (!rt.ok()) return rt.status();
  d->runtime_ = std::move(*rt);

  service::ServiceContext& ctx = d->context_;
  ctx.store = d->store_.get();
  ctx.runtime = d->runtime_.get();
  ctx.version = std::move(version);
  ctx.started_steady = std::chrono::steady_clock::now();
  ctx.started_wall = std::chrono::system_clock::now();
  ctx.command_timeout = milliseconds(config.command_timeout_ms());
  // A stored map must also fit into a response (export sends it).
  ctx.max_map_bytes = config.max_response_bytes();
  ctx.objects = components.detector;
  d->robot_ = std::make_unique<service::RobotService>(&ctx);
  d->rooms_ = std::make_unique<service::RoomService>(&ctx);
  d->objects_ = std::make_unique<service::ObjectService>(&ctx);
  d->maps_ = std::make_unique<service::MapService>(&ctx);
  d->search_ = std::make_unique<service::SearchService>(&ctx);
  d->recorder_ = std::make_unique<service::SearchRecorder>(&ctx);
  return d;
}

std::string Daemon::StatusLine() const {
  const auto unhealthy = runtime_->UnhealthyLoops();
  const auto stream = runtime_->intake().Status();
  std::string source = runtime_->devices().kind;
  if (source == "replay" || source == "sim") {
    absl::StrAppend(&source, " ", static_cast<int>(stream->fraction * 100.0 + 0.5), "%");
    if (stream->state == drivers::StreamState::kFinished) absl::StrAppend(&source, " done");
    if (stream->state == drivers::StreamState::kFailed) absl::StrAppend(&source, " FAILED");
  }
  if (!unhealthy.empty()) {
    return absl::StrCat("UNHEALTHY: loop stalled: ", absl::StrJoin(unhealthy, ", "), "; source ",
                        source);
  }
  return absl::StrCat("serving gRPC ", grpc_address_,
                      rest_port_ ? absl::StrCat(", REST :", rest_port_) : std::string(),
                      "; source ", source, "; scans ", runtime_->mapper().status()->laser_scans);
}

absl::Status Daemon::Start() {
  if (absl::Status s = runtime_->Start(); !s.ok()) return s;
  recorder_->Start();
  rpc::Services services{robot_.get(), rooms_.get(), objects_.get(), maps_.get(), search_.get()};
  rpc::GrpcServer::Options grpc_options;
  grpc_options.listen = config_.listen();
  grpc_options.max_request_bytes = static_cast<int>(config_.max_request_bytes());
  grpc_options.max_response_bytes = static_cast<int>(config_.max_response_bytes());
  auto grpc_server = rpc::GrpcServer::Start(grpc_options, services);
  if (!grpc_server.ok()) return grpc_server.status();
  grpc_server_ = std::move(*grpc_server);
  grpc_address_ = grpc_server_->address();
  if (config_.rest_listen() != "off") {
    rest::RestGateway::Options options;
    options.threads = config_.rest_threads();
    options.max_request_bytes = config_.max_request_bytes();
    rest_ = std::make_unique<rest::RestGateway>(services, options);
    auto port = rest_->Start(config_.rest_listen());
    if (!port.ok()) return port.status();
    rest_port_ = *port;
  }
  return absl::OkStatus();
}

bool Daemon::Shutdown() {
  if (shut_down_) return clean_stop_;
  shut_down_ = true;
  context_.shutting_down.store(true);
  // Calls waiting for the mapping loop fail now instead of holding the
  // servers' shutdown.
  if (runtime_) runtime_->mapper().commands().Close();
  const auto grace = milliseconds(config_.shutdown_grace_ms());
  // gRPC: stop accepting, wait for in-flight calls up to the grace period,
  // then cancel what is left. REST the same, in parallel.
  std::thread rest_stop([this] {
    if (rest_) rest_->Stop();
  });
  if (grpc_server_) grpc_server_->Shutdown(std::chrono::system_clock::now() + grace);
  rest_stop.join();
  if (runtime_) clean_stop_ = runtime_->Stop();
  // The last sightings are written before the store closes; nothing uses
  // the store after.
  if (recorder_) recorder_->Stop();
  recorder_.reset();
  context_.store = nullptr;
  store_.reset();  // closes SQLite (checkpoints the WAL)
  return clean_stop_;
}

}  // namespace seekmap::daemon
