#include "clients/cli/cli_commands.h"

#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <system_error>
#include <utility>

#include "clients/cli/cli_format.h"

namespace seekmap::cli {
namespace {

using Align = Table::Align;

constexpr std::array<const char*, 17> kStatusCodeNames = {
    "OK",        "CANCELLED",      "UNKNOWN",           "INVALID_ARGUMENT",   "DEADLINE_EXCEEDED",
    "NOT_FOUND", "ALREADY_EXISTS", "PERMISSION_DENIED", "RESOURCE_EXHAUSTED", "FAILED_PRECONDITION",
    "ABORTED",   "OUT_OF_RANGE",   "UNIMPLEMENTED",     "INTERNAL",           "UNAVAILABLE",
    "DATA_LOSS", "UNAUTHENTICATED"};

// strerror without its shared buffer.
std::string ErrnoMessage(int error) { return std::generic_category().message(error); }

const char* YesNo(bool value) { return value ? "yes" : "no"; }

std::string Quoted(const std::string& text) { return "\"" + text + "\""; }

// Prints "key:" padded to a fixed width, then the value.
void Field(std::ostream& out, std::string_view key, const std::string& value) {
  constexpr size_t kKeyWidth = 13;
  std::string line(key);
  line += ':';
  if (line.size() < kKeyWidth) line.append(kKeyWidth - line.size(), ' ');
  out << line << ' ' << value << "\n";
}

std::string FormatNumber(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

std::string SourceStateName(v1::SourceState state) {
  std::string name = v1::SourceState_Name(state);
  if (name.empty()) return "unknown (" + std::to_string(static_cast<int>(state)) + ")";
  constexpr std::string_view kPrefix = "SOURCE_STATE_";
  if (name.rfind(kPrefix, 0) == 0) name.erase(0, kPrefix.size());
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return name;
}

std::string FormatPose(const v1::Pose2D& pose) {
  return FormatNumber("x %.3f m, ", pose.x_m()) + FormatNumber("y %.3f m, ", pose.y_m()) +
         FormatNumber("theta %.3f rad", pose.theta_rad());
}

std::string DescribeMap(const v1::MapInfo& map) {
  return Quoted(map.name()) + " (" + std::to_string(map.laser_scans()) + " scans, " +
         FormatBytes(map.size_bytes()) + (map.active() ? ", active)" : ")");
}

std::string DescribeImage(const std::string& png) {
  return png.empty() ? "none" : FormatBytes(png.size()) + " PNG";
}

}  // namespace

std::string StatusCodeName(grpc::StatusCode code) {
  const auto index = static_cast<size_t>(code);
  if (index < kStatusCodeNames.size()) return kStatusCodeNames[index];
  return "CODE_" + std::to_string(static_cast<int>(code));
}

Commands::Commands(std::shared_ptr<grpc::ChannelInterface> channel, CommandOptions options,
                   std::ostream& out, std::ostream& err)
    : channel_(std::move(channel)),
      options_(std::move(options)),
      out_(out),
      err_(err),
      robot_(v1::RobotService::NewStub(channel_)),
      rooms_(v1::RoomService::NewStub(channel_)),
      objects_(v1::ObjectService::NewStub(channel_)),
      maps_(v1::MapService::NewStub(channel_)),
      search_(v1::SearchService::NewStub(channel_)) {}

std::unique_ptr<grpc::ClientContext> Commands::NewContext() const {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() + options_.timeout);
  return context;
}

int Commands::RpcFailed(std::string_view rpc, const grpc::Status& status) const {
  err_ << "seekmap: " << rpc << " failed: " << StatusCodeName(status.error_code());
  if (!status.error_message().empty()) err_ << ": " << status.error_message();
  err_ << "\n";
  if (status.error_code() == grpc::StatusCode::UNAVAILABLE &&
      channel_->GetState(/*try_to_connect=*/false) != GRPC_CHANNEL_READY) {
    // UNAVAILABLE on a channel that never got ready means no connection,
    // not a server-side "try again" (e.g. SaveMap's busy mapping loop).
    err_ << "seekmap: cannot connect to seekmapd at " << options_.server
         << "; is it running? Choose the server with --server ADDR (host:port or unix:/path) "
            "or the SEEKMAP_SERVER environment variable.\n";
  } else if (status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
    err_ << "seekmap: no answer from " << options_.server << " within "
         << FormatNumber("%g", static_cast<double>(options_.timeout.count()) / 1000.0)
         << " s; allow longer with --timeout SECONDS.\n";
  }
  return kExitFailure;
}

int Commands::PrintJson(const google::protobuf::Message& message) const {
  google::protobuf::util::JsonPrintOptions json_options;
  json_options.add_whitespace = true;
  json_options.always_print_primitive_fields = true;
  json_options.preserve_proto_field_names = false;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(message, &json, json_options);
  if (!status.ok()) {
    err_ << "seekmap: cannot print the " << message.GetTypeName()
         << " as JSON: " << status.ToString() << "\n";
    return kExitFailure;
  }
  out_ << json;
  if (json.empty() || json.back() != '\n') out_ << "\n";
  return kExitOk;
}

bool Commands::SaveBytes(const std::string& what, const std::string& bytes,
                         const std::string& path) const {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path target(path);
  // Devices and pipes (/dev/stdout) are written in place; regular files go
  // through a temporary in the same directory and a rename.
  const bool in_place = fs::exists(target, ec) && !fs::is_regular_file(target, ec);
  const std::string write_path =
      in_place ? path : path + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  std::FILE* file = std::fopen(write_path.c_str(), "wb");
  if (file == nullptr) {
    err_ << "seekmap: cannot write the " << what << " to " << path << ": " << ErrnoMessage(errno)
         << "\n";
    return false;
  }
  const size_t written = std::fwrite(bytes.data(), 1, bytes.size(), file);
  const int write_errno = errno;
  const bool closed = std::fclose(file) == 0;
  if (written != bytes.size() || !closed) {
    err_ << "seekmap: cannot write the " << what << " to " << path << ": "
         << ErrnoMessage(written != bytes.size() ? write_errno : errno) << "\n";
    if (!in_place) fs::remove(write_path, ec);
    return false;
  }
  if (!in_place) {
    fs::rename(write_path, target, ec);
    if (ec) {
      err_ << "seekmap: cannot write the " << what << " to " << path << ": " << ec.message()
           << "\n";
      fs::remove(write_path, ec);
      return false;
    }
  }
  return true;
}

int Commands::Status() {
  v1::GetStatusResponse response;
  const auto context = NewContext();
  const grpc::Status status = robot_->GetStatus(context.get(), v1::GetStatusRequest(), &response);
  if (!status.ok()) return RpcFailed("GetStatus", status);
  if (options_.json) return PrintJson(response);

  Field(out_, "version", response.version());
  Field(out_, "started", FormatLocalTime(response.started_at()));
  Field(out_, "uptime", FormatDuration(response.uptime_s()));
  Field(out_, "active map", response.active_map());
  Field(out_, "pose", response.has_pose() ? FormatPose(response.pose()) : "-");
  switch (response.mapping_mode()) {
    case v1::MAPPING_MODE_MAPPING:
      Field(out_, "mode", "mapping");
      break;
    case v1::MAPPING_MODE_LOCALIZING:
      Field(out_, "mode",
            response.localized()
                ? FormatNumber("localised in the map (score %.2f)", response.localization_score())
            : response.localization_ambiguous()
                ? FormatNumber("localising: %.0f look-alike places, moving tells them apart",
                               response.localization_hypotheses())
                : std::string("localising: searching the map"));
      break;
    case v1::MAPPING_MODE_EXTENDING:
      Field(out_, "mode", "mapping on in the loaded map (localised; new space extends it)");
      break;
    case v1::MAPPING_MODE_ODOMETRY:
      Field(out_, "mode", "odometry only");
      break;
    default:
      break;
  }
  if (response.consistency().evaluated()) {
    const v1::MapConsistency& c = response.consistency();
    Field(out_, "map consistency",
          FormatNumber("%.2f %% of ", 100.0 * c.contradiction_ratio()) +
              std::to_string(c.tested_endpoints()) + " endpoints contradict the map (" +
              std::to_string(c.nodes()) + " nodes; worst 30 s block " +
              FormatNumber("%.1f %%", 100.0 * c.worst_block_ratio()) +
              FormatNumber(" from %.0f s)", c.worst_block_start_s()));
  }
  Field(out_, "healthy", YesNo(response.healthy()));

  out_ << "\n";
  const v1::SourceStatus& source = response.source();
  Field(out_, "source", source.kind().empty() ? "-" : source.kind());
  if (!source.description().empty()) Field(out_, "description", source.description());
  Field(out_, "state", SourceStateName(source.state()));
  Field(out_, "progress", FormatNumber("%.1f %%", source.progress() * 100.0));
  Field(out_, "messages",
        std::to_string(source.messages()) + " (" + std::to_string(source.laser_scans()) +
            " laser scans, " + std::to_string(source.odometry_readings()) + " odometry readings)");
  Field(out_, "skipped", std::to_string(source.skipped_lines()) + " lines");
  if (source.log_time_s() > 0 || source.log_duration_s() > 0) {
    std::string log_time = FormatNumber("%.1f s", source.log_time_s());
    if (source.log_duration_s() > 0)
      log_time += FormatNumber(" of %.1f s", source.log_duration_s());
    log_time +=
        source.speed() > 0 ? FormatNumber(", speed %gx", source.speed()) : ", as fast as possible";
    Field(out_, "log time", log_time);
  }
  Field(out_, "error", source.error().empty() ? "-" : source.error());

  out_ << "\n";
  if (response.loops().empty()) {
    out_ << "(no loops)\n";
    return kExitOk;
  }
  Table loops({{"LOOP"},
               {"PERIOD MS", Align::kRight},
               {"LAST MS", Align::kRight},
               {"MAX MS", Align::kRight},
               {"CYCLES", Align::kRight},
               {"DEADLINE MISSES", Align::kRight},
               {"HEALTHY"}});
  for (const v1::LoopStatus& loop : response.loops()) {
    loops.AddRow({loop.name(), FormatMicrosAsMillis(loop.period_us()),
                  FormatMicrosAsMillis(loop.last_latency_us()),
                  FormatMicrosAsMillis(loop.max_latency_us()), std::to_string(loop.cycles()),
                  std::to_string(loop.deadline_misses()), YesNo(loop.healthy())});
  }
  loops.Print(out_);
  return kExitOk;
}

int Commands::Rooms() {
  v1::ListRoomsResponse response;
  const auto context = NewContext();
  const grpc::Status status = rooms_->ListRooms(context.get(), v1::ListRoomsRequest(), &response);
  if (!status.ok()) return RpcFailed("ListRooms", status);
  if (options_.json) return PrintJson(response);

  out_ << "map: " << response.map() << "\n";
  if (response.rooms().empty()) {
    out_ << "(no rooms)\n";
    return kExitOk;
  }
  Table table({{"ROOM ID", Align::kRight},
               {"LABEL"},
               {"MAPPED"},
               {"AREA M2", Align::kRight},
               {"NODES", Align::kRight},
               {"ROBOT"}});
  for (const v1::Room& room : response.rooms()) {
    char area[32] = "-";
    if (room.mapped()) std::snprintf(area, sizeof(area), "%.1f", room.area_m2());
    table.AddRow({std::to_string(room.room_id()), room.label().empty() ? "-" : room.label(),
                  YesNo(room.mapped()), area, room.mapped() ? std::to_string(room.nodes()) : "-",
                  room.robot_inside() ? "here" : ""});
  }
  table.Print(out_);
  return kExitOk;
}

int Commands::LabelRoom(uint64_t room_id, const std::string& name) {
  v1::LabelRoomRequest request;
  request.set_room_id(room_id);
  request.set_name(name);
  v1::Room response;
  const auto context = NewContext();
  const grpc::Status status = rooms_->LabelRoom(context.get(), request, &response);
  if (!status.ok()) return RpcFailed("LabelRoom", status);
  if (options_.json) return PrintJson(response);
  out_ << "Room " << response.room_id() << " is now labelled " << Quoted(response.label()) << ".\n";
  return kExitOk;
}

int Commands::ClearLabel(uint64_t room_id) {
  v1::ClearLabelRequest request;
  request.set_room_id(room_id);
  v1::Room response;
  const auto context = NewContext();
  const grpc::Status status = rooms_->ClearLabel(context.get(), request, &response);
  if (!status.ok()) return RpcFailed("ClearLabel", status);
  if (options_.json) return PrintJson(response);
  out_ << "Room " << response.room_id() << " has no label now.\n";
  return kExitOk;
}

int Commands::Objects() {
  v1::ListObjectsResponse response;
  const auto context = NewContext();
  const grpc::Status status =
      objects_->ListObjects(context.get(), v1::ListObjectsRequest(), &response);
  if (!status.ok()) return RpcFailed("ListObjects", status);
  if (options_.json) return PrintJson(response);

  if (response.objects().empty()) {
    out_ << "(no objects)\n";
    return kExitOk;
  }
  Table table({{"ID", Align::kRight}, {"NAME"}, {"CREATED"}, {"MODEL SIZE", Align::kRight}});
  for (const v1::Object& object : response.objects()) {
    table.AddRow({std::to_string(object.object_id()), object.name(),
                  FormatLocalTime(object.created_at()), FormatBytes(object.model_bytes())});
  }
  table.Print(out_);
  return kExitOk;
}

int Commands::GetObject(const ObjectQuery& query) {
  v1::GetObjectRequest request;
  if (query.object_id != 0) {
    request.set_object_id(query.object_id);
  } else {
    request.set_name(query.name);
  }
  v1::Object response;
  const auto context = NewContext();
  const grpc::Status status = objects_->GetObject(context.get(), request, &response);
  if (!status.ok()) return RpcFailed("GetObject", status);

  int exit_code = options_.json ? PrintJson(response) : kExitOk;
  if (!options_.json) {
    Field(out_, "id", std::to_string(response.object_id()));
    Field(out_, "name", response.name());
    Field(out_, "created", FormatLocalTime(response.created_at()));
    Field(out_, "model",
          FormatBytes(response.model_bytes()) + " (" + std::to_string(response.model_bytes()) +
              " bytes), format version " + std::to_string(response.model_version()));
    Field(out_, "thumbnail", DescribeImage(response.thumbnail_png()));
    Field(out_, "mask", DescribeImage(response.mask_png()));
  }
  const struct {
    const char* what;
    const std::string& bytes;
    const std::string& path;
  } images[] = {{"thumbnail", response.thumbnail_png(), query.thumbnail_path},
                {"mask", response.mask_png(), query.mask_path}};
  for (const auto& image : images) {
    if (image.path.empty()) continue;
    if (image.bytes.empty()) {
      err_ << "seekmap: object " << response.object_id() << " has no " << image.what
           << "; nothing written to " << image.path << "\n";
      exit_code = kExitFailure;
      continue;
    }
    if (!SaveBytes(image.what, image.bytes, image.path)) {
      exit_code = kExitFailure;
      continue;
    }
    // In JSON mode stdout carries only the JSON document.
    if (!options_.json) out_ << "Saved the " << image.what << " to " << image.path << ".\n";
  }
  return exit_code;
}

int Commands::RenameObject(uint64_t object_id, const std::string& new_name) {
  v1::RenameObjectRequest request;
  request.set_object_id(object_id);
  request.set_new_name(new_name);
  v1::Object response;
  const auto context = NewContext();
  const grpc::Status status = objects_->RenameObject(context.get(), request, &response);
  if (!status.ok()) return RpcFailed("RenameObject", status);
  if (options_.json) return PrintJson(response);
  out_ << "Object " << response.object_id() << " is now named " << Quoted(response.name()) << ".\n";
  return kExitOk;
}

int Commands::DeleteObject(uint64_t object_id) {
  v1::DeleteObjectRequest request;
  request.set_object_id(object_id);
  v1::DeleteObjectResponse response;
  const auto context = NewContext();
  const grpc::Status status = objects_->DeleteObject(context.get(), request, &response);
  if (!status.ok()) return RpcFailed("DeleteObject", status);
  if (options_.json) return PrintJson(response);
  out_ << "Deleted object " << object_id << ".\n";
  return kExitOk;
}

int Commands::Maps() {
  v1::ListMapsResponse response;
  const auto context = NewContext();
  const grpc::Status status = maps_->ListMaps(context.get(), v1::ListMapsRequest(), &response);
  if (!status.ok()) return RpcFailed("ListMaps", status);
  if (options_.json) return PrintJson(response);

  if (response.maps().empty()) {
    out_ << "(no maps)\n";
    return kExitOk;
  }
  Table table(
      {{"NAME"}, {"ACTIVE"}, {"SCANS", Align::kRight}, {"SIZE", Align::kRight}, {"UPDATED"}});
  for (const v1::MapInfo& map : response.maps()) {
    table.AddRow({map.name(), map.active() ? "*" : "", std::to_string(map.laser_scans()),
                  FormatBytes(map.size_bytes()), FormatLocalTime(map.updated_at())});
  }
  table.Print(out_);
  return kExitOk;
}

int Commands::SaveMap(const std::string& name, bool overwrite) {
  v1::SaveMapRequest request;
  request.set_name(name);
  request.set_overwrite(overwrite);
  v1::MapInfo response;
  const auto context = NewContext();
  const grpc::Status status = maps_->SaveMap(context.get(), request, &response);
  if (!status.ok()) return RpcFailed("SaveMap", status);
  if (options_.json) return PrintJson(response);
  out_ << "Saved map " << DescribeMap(response) << ".\n";
  return kExitOk;
}

int Commands::LoadMap(const std::string& name) {
  v1::LoadMapRequest request;
  request.set_name(name);
  v1::MapInfo response;
  const auto context = NewContext();
  const grpc::Status status = maps_->LoadMap(context.get(), request, &response);
  if (!status.ok()) return RpcFailed("LoadMap", status);
  if (options_.json) return PrintJson(response);
  out_ << "Loaded map " << DescribeMap(response) << ".\n";
  return kExitOk;
}

int Commands::DeleteMap(const std::string& name) {
  v1::DeleteMapRequest request;
  request.set_name(name);
  v1::DeleteMapResponse response;
  const auto context = NewContext();
  const grpc::Status status = maps_->DeleteMap(context.get(), request, &response);
  if (!status.ok()) return RpcFailed("DeleteMap", status);
  if (options_.json) return PrintJson(response);
  out_ << "Deleted map " << Quoted(name) << ".\n";
  return kExitOk;
}

namespace {

std::string SearchStateText(v1::Search::State state) {
  switch (state) {
    case v1::Search::RUNNING:
      return "running";
    case v1::Search::SUCCEEDED:
      return "succeeded";
    case v1::Search::FAILED:
      return "failed";
    case v1::Search::CANCELLED:
      return "cancelled";
    default:
      return "unknown";
  }
}

std::string RoomText(uint64_t room_id, const std::string& label) {
  if (!label.empty()) return label;
  return room_id == 0 ? std::string("no room") : "room " + std::to_string(room_id);
}

std::string PlaceText(const v1::ObjectPlace& p) {
  char at[96];
  std::snprintf(at, sizeof at, "(%.2f, %.2f) +- %.2f m", p.x_m(), p.y_m(),
                std::sqrt(std::max(0.0, p.cov_xx() + p.cov_yy())));
  return p.name() + " in " + RoomText(p.room_id(), p.room_label()) + " at " + at;
}

}  // namespace

void Commands::PrintSearch(const v1::Search& s) const {
  out_ << "Search " << s.search_id() << " " << SearchStateText(s.state()) << ": stop "
       << std::min(s.stop() + 1, s.stops_planned()) << " of " << s.stops_planned() << ", views "
       << s.views_done() << " of " << s.views_planned() << ", " << s.candidates_checked()
       << " candidates checked, " << s.sightings() << " sightings";
  if (!s.message().empty()) out_ << " (" << s.message() << ")";
  out_ << "\n";
  for (const v1::ObjectPlace& p : s.found()) out_ << "  found " << PlaceText(p) << "\n";
}

int Commands::Search(const std::vector<std::string>& names, const std::vector<uint64_t>& rooms) {
  v1::StartSearchRequest request;
  for (const std::string& n : names) request.add_object_names(n);
  for (uint64_t r : rooms) request.add_room_ids(r);
  v1::Search started;
  {
    const auto context = NewContext();
    const grpc::Status status = search_->StartSearch(context.get(), request, &started);
    if (!status.ok()) return RpcFailed("StartSearch", status);
  }
  if (!options_.json) PrintSearch(started);
  // Followed without a deadline: a search takes minutes.
  grpc::ClientContext context;
  v1::WatchSearchRequest watch;
  watch.set_search_id(started.search_id());
  auto reader = search_->WatchSearch(&context, watch);
  v1::Search update, last = started;
  while (reader->Read(&update)) {
    const bool news = update.stop() != last.stop() || update.found_size() != last.found_size() ||
                      update.state() != last.state();
    last = update;
    if (news && !options_.json) PrintSearch(update);
  }
  const grpc::Status finished = reader->Finish();
  if (!finished.ok()) return RpcFailed("WatchSearch", finished);
  if (options_.json) return PrintJson(last);
  return last.state() == v1::Search::FAILED ? kExitFailure : kExitOk;
}

int Commands::SearchStatus() {
  v1::Search response;
  const auto context = NewContext();
  const grpc::Status status = search_->GetSearch(context.get(), {}, &response);
  if (!status.ok()) return RpcFailed("GetSearch", status);
  if (options_.json) return PrintJson(response);
  PrintSearch(response);
  return kExitOk;
}

int Commands::CancelSearch() {
  v1::Search response;
  const auto context = NewContext();
  const grpc::Status status = search_->CancelSearch(context.get(), {}, &response);
  if (!status.ok()) return RpcFailed("CancelSearch", status);
  if (options_.json) return PrintJson(response);
  PrintSearch(response);
  return kExitOk;
}

int Commands::WhereIs(const std::string& name) {
  v1::WhereIsRequest request;
  request.set_name(name);
  v1::ObjectPlace response;
  const auto context = NewContext();
  const grpc::Status status = search_->WhereIs(context.get(), request, &response);
  if (!status.ok()) return RpcFailed("WhereIs", status);
  if (options_.json) return PrintJson(response);
  out_ << response.sentence() << "\n"
       << "  " << PlaceText(response) << ", last seen " << FormatLocalTime(response.last_seen())
       << ", " << response.sighting_count() << " sightings" << (response.moved() ? ", moved" : "")
       << "\n";
  return kExitOk;
}

int Commands::RoomObjects(uint64_t room_id) {
  v1::ListRoomObjectsRequest request;
  request.set_room_id(room_id);
  v1::ListRoomObjectsResponse response;
  const auto context = NewContext();
  const grpc::Status status = search_->ListRoomObjects(context.get(), request, &response);
  if (!status.ok()) return RpcFailed("ListRoomObjects", status);
  if (options_.json) return PrintJson(response);
  if (response.objects().empty()) {
    out_ << "(no objects placed in " << RoomText(room_id, response.room_label()) << ")\n";
    return kExitOk;
  }
  Table table({{"NAME"},
               {"X M", Align::kRight},
               {"Y M", Align::kRight},
               {"LAST SEEN"},
               {"SIGHTINGS", Align::kRight},
               {"MOVED"}});
  for (const v1::ObjectPlace& p : response.objects()) {
    char x[32], y[32];
    std::snprintf(x, sizeof x, "%.2f", p.x_m());
    std::snprintf(y, sizeof y, "%.2f", p.y_m());
    table.AddRow({p.name(), x, y, FormatLocalTime(p.last_seen()),
                  std::to_string(p.sighting_count()), p.moved() ? "moved" : ""});
  }
  table.Print(out_);
  return kExitOk;
}

int Commands::FetchGoal(const std::string& name, uint64_t room_id) {
  v1::FetchGoalRequest request;
  request.set_name(name);
  request.set_room_id(room_id);
  v1::FetchGoalResponse response;
  const auto context = NewContext();
  const grpc::Status status = search_->FetchGoal(context.get(), request, &response);
  if (!status.ok()) return RpcFailed("FetchGoal", status);
  if (options_.json) return PrintJson(response);
  out_ << response.sentence() << "\n";
  char line[160];
  if (response.known()) {
    std::snprintf(line, sizeof line,
                  "  approach (%.2f, %.2f) heading %.2f rad, path %.1f m over %d waypoints%s\n",
                  response.approach().x_m(), response.approach().y_m(),
                  response.approach().theta_rad(), response.path_length_m(), response.path_size(),
                  response.redetect() ? ", re-detect on arrival" : "");
    out_ << line;
  } else {
    for (const v1::Point2D& p : response.search_stops()) {
      std::snprintf(line, sizeof line, "  stop (%.2f, %.2f)\n", p.x_m(), p.y_m());
      out_ << line;
    }
  }
  return kExitOk;
}

}  // namespace seekmap::cli
