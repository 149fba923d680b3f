#include "daemon/config/config.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"
#include "core/common/status_macros.h"
#include "daemon/convert/config.h"
#include "daemon/convert/options.h"
#include "drivers/sim/simulator.h"
#include "google/protobuf/io/tokenizer.h"
#include "google/protobuf/text_format.h"

namespace seekmap::config {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::TextFormat;

constexpr uint32_t kMiB = 1024 * 1024;

class CollectFirstError : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, int column, const std::string& message) override {
    if (error.empty()) {
      line_ = line;
      column_ = column;
      error = message;
    }
  }
  void AddWarning(int, int, const std::string&) override {}
  std::string error;
  int line_ = -1;
  int column_ = -1;
};

// Finds where a (possibly nested) field was written, for error messages.
class Locator {
 public:
  Locator(const TextFormat::ParseInfoTree* tree, std::string source)
      : tree_(tree), source_(std::move(source)) {}

  // `path` is "loops.mapping_period_ms". Returns "file:LINE: path" or, when
  // the field came from a flag, "flag: path".
  std::string Where(const Message& root, const std::string& path,
                    const std::string& flag = "") const {
    if (!flag.empty()) return flag;
    const TextFormat::ParseInfoTree* tree = tree_;
    const Message* msg = &root;
    std::string rest = path;
    int line = -1;
    while (tree != nullptr && msg != nullptr) {
      const size_t dot = rest.find('.');
      const std::string name = rest.substr(0, dot);
      const FieldDescriptor* field = msg->GetDescriptor()->FindFieldByName(name);
      if (field == nullptr) break;
      if (dot == std::string::npos) {
        // A repeated field: where its first value was written.
        const auto loc = tree->GetLocation(field, field->is_repeated() ? 0 : -1);
        line = loc.line;
        break;
      }
      const auto loc = tree->GetLocation(field, -1);
      line = loc.line;
      tree = tree->GetTreeForNested(field, -1);
      msg = &msg->GetReflection()->GetMessage(*msg, field);
      rest = rest.substr(dot + 1);
    }
    if (line >= 0) return absl::StrCat(source_, ":", line + 1, ": ", path);
    return absl::StrCat(source_, ": ", path);
  }

 private:
  const TextFormat::ParseInfoTree* tree_;
  std::string source_;
};

absl::Status Invalid(const std::string& where, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(where, ": ", what));
}

// Validates "HOST:PORT" (or "unix:/path" when allowed).
absl::Status CheckAddress(const std::string& where, const std::string& address, bool allow_unix) {
  if (allow_unix && address.rfind("unix:", 0) == 0) {
    if (address.size() <= 5) return Invalid(where, "unix socket path is empty");
    return absl::OkStatus();
  }
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0) {
    return Invalid(where, absl::StrCat("expected HOST:PORT", allow_unix ? " or unix:/path" : "",
                                       ", got '", address, "'"));
  }
  const std::string port = address.substr(colon + 1);
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos || std::stoi(port) > 65535) {
    return Invalid(where, absl::StrCat("port must be 0..65535, got '", port, "'"));
  }
  return absl::OkStatus();
}

absl::Status CheckRange(const std::string& where, uint64_t value, uint64_t lo, uint64_t hi) {
  if (value < lo || value > hi) {
    return Invalid(where, absl::StrCat("must be in ", lo, "..", hi, ", got ", value));
  }
  return absl::OkStatus();
}

std::string FlagName(bool from_flag, const char* name) {
  return from_flag ? std::string(name) : std::string();
}

absl::Status ValidateReplay(v1::DaemonConfig* c, const Locator& at, const FlagOverrides& flags) {
  v1::ReplayConfig* replay = c->mutable_replay();
  if (!replay->has_file() || replay->file().empty()) {
    return Invalid(at.Where(*c, "replay.file", FlagName(flags.replay_file.has_value(), "--replay")),
                   "a replay needs a log file");
  }
  if (!replay->has_speed()) replay->set_speed(1.0);
  if (!std::isfinite(replay->speed()) || replay->speed() < 0.0 || replay->speed() > 1000.0) {
    return Invalid(
        at.Where(*c, "replay.speed", FlagName(flags.replay_speed.has_value(), "--replay-speed")),
        absl::StrCat("must be in 0..1000 (0 = as fast as possible), got ", replay->speed()));
  }
  if (!replay->has_skip_malformed()) replay->set_skip_malformed(false);
  return absl::OkStatus();
}

absl::Status ValidateSim(v1::DaemonConfig* c, const Locator& at, const FlagOverrides& flags) {
  v1::SimulatorConfig* sim = c->mutable_sim();
  if (!sim->has_floor_plan()) sim->set_floor_plan("");
  if (!sim->has_floor_plan_resolution_m()) sim->set_floor_plan_resolution_m(0.05);
  if (!std::isfinite(sim->floor_plan_resolution_m()) || sim->floor_plan_resolution_m() < 0.005 ||
      sim->floor_plan_resolution_m() > 1.0) {
    return Invalid(at.Where(*c, "sim.floor_plan_resolution_m"),
                   absl::StrCat("must be in 0.005..1 (metres per pixel), got ",
                                sim->floor_plan_resolution_m()));
  }
  if (!sim->has_speed()) sim->set_speed(1.0);
  if (!std::isfinite(sim->speed()) || sim->speed() < 0.0 || sim->speed() > 1000.0) {
    return Invalid(
        at.Where(*c, "sim.speed", FlagName(flags.sim_speed.has_value(), "--sim-speed")),
        absl::StrCat("must be in 0..1000 (0 = as fast as possible), got ", sim->speed()));
  }
  if (!sim->has_seed()) sim->set_seed(1);
  if (!sim->has_driver_period_s()) sim->set_driver_period_s(0.1);
  if (!std::isfinite(sim->driver_period_s()) || sim->driver_period_s() < 0.01 ||
      sim->driver_period_s() > 1.0) {
    return Invalid(at.Where(*c, "sim.driver_period_s"),
                   absl::StrCat("must be in 0.01..1 s, got ", sim->driver_period_s()));
  }
  if (!sim->has_continue_after_tour()) sim->set_continue_after_tour(false);
  // The scene's defaults and checks are the simulator's own.
  v1::SimulatorScene* scene = sim->mutable_scene();
  const drivers::SimSceneOptions defaults;
  if (!scene->has_photos_dir()) scene->set_photos_dir(defaults.photos_dir);
  if (!scene->has_textures()) scene->set_textures(defaults.textures);
  if (!scene->has_wall_height_m()) scene->set_wall_height_m(defaults.wall_height_m);
  if (absl::Status s = convert::ToSimulatorOptions(*sim).scene.Validate(); !s.ok()) {
    return Invalid(
        at.Where(*c, "sim.scene", FlagName(flags.sim_photos.has_value(), "--sim-photos")),
        absl::StrCat("sim.", s.message()));
  }
  return absl::OkStatus();
}

absl::Status ValidateRobot(v1::DaemonConfig* c, const Locator& at) {
  v1::RobotConfig* robot = c->mutable_robot();
  v1::RobotConfig::Laser* laser = robot->mutable_laser();
  if (laser->port().empty()) return Invalid(at.Where(*c, "robot.laser.port"), "is required");
  if (!laser->has_baud()) laser->set_baud(38400);
  if (laser->baud() != 9600 && laser->baud() != 19200 && laser->baud() != 38400 &&
      laser->baud() != 500000) {
    return Invalid(at.Where(*c, "robot.laser.baud"),
                   absl::StrCat("must be 9600, 19200, 38400 or 500000, got ", laser->baud()));
  }
  if (!laser->has_variant()) laser->set_variant("180/1");
  if (laser->variant() != "180/1" && laser->variant() != "180/0.5" &&
      laser->variant() != "100/0.25") {
    return Invalid(at.Where(*c, "robot.laser.variant"),
                   absl::StrCat("must be \"180/1\", \"180/0.5\" or \"100/0.25\", got \"",
                                laser->variant(), "\""));
  }
  v1::RobotConfig::Base* base = robot->mutable_base();
  if (base->port().empty()) return Invalid(at.Where(*c, "robot.base.port"), "is required");
  if (!base->has_baud()) base->set_baud(38400);
  SEEKMAP_RETURN_IF_ERROR(CheckRange(at.Where(*c, "robot.base.baud"), base->baud(), 9600, 115200));
  if (!base->has_max_speed_mps()) base->set_max_speed_mps(0.5);
  if (!(base->max_speed_mps() > 0.0 && base->max_speed_mps() <= 3.0)) {
    return Invalid(at.Where(*c, "robot.base.max_speed_mps"),
                   absl::StrCat("must be in (0, 3], got ", base->max_speed_mps()));
  }
  if (!base->has_max_angular_speed_radps()) base->set_max_angular_speed_radps(1.0);
  if (!(base->max_angular_speed_radps() > 0.0 && base->max_angular_speed_radps() <= 6.0)) {
    return Invalid(at.Where(*c, "robot.base.max_angular_speed_radps"),
                   absl::StrCat("must be in (0, 6], got ", base->max_angular_speed_radps()));
  }
  if (!base->has_command_timeout_ms()) base->set_command_timeout_ms(500);
  SEEKMAP_RETURN_IF_ERROR(CheckRange(at.Where(*c, "robot.base.command_timeout_ms"),
                                     base->command_timeout_ms(), 50, 10000));
  v1::RobotConfig::Ptz* ptz = robot->mutable_ptz();
  if (!ptz->has_port()) ptz->set_port("");
  if (!ptz->has_baud()) ptz->set_baud(9600);
  SEEKMAP_RETURN_IF_ERROR(CheckRange(at.Where(*c, "robot.ptz.baud"), ptz->baud(), 1200, 115200));
  v1::RobotConfig::Camera* camera = robot->mutable_camera();
  if (!camera->has_device()) camera->set_device("/dev/video0");
  if (!camera->has_width_px()) camera->set_width_px(640);
  if (!camera->has_height_px()) camera->set_height_px(480);
  SEEKMAP_RETURN_IF_ERROR(
      CheckRange(at.Where(*c, "robot.camera.width_px"), camera->width_px(), 16, 4096));
  SEEKMAP_RETURN_IF_ERROR(
      CheckRange(at.Where(*c, "robot.camera.height_px"), camera->height_px(), 16, 4096));
  return absl::OkStatus();
}

absl::Status ValidateSource(v1::DaemonConfig* c, const Locator& at, const FlagOverrides& flags) {
  // The built-in default: the simulator.
  if (c->source_case() == v1::DaemonConfig::SOURCE_NOT_SET) c->mutable_sim();
  const bool sim_flags = flags.sim_floor_plan.has_value() || flags.sim_speed.has_value() ||
                         flags.sim_photos.has_value();
  if (sim_flags && c->source_case() != v1::DaemonConfig::kSim) {
    return Invalid(flags.sim_speed.has_value()    ? "--sim-speed"
                   : flags.sim_photos.has_value() ? "--sim-photos"
                                                  : "--sim-floor-plan",
                   "the sensor source is not the simulator");
  }
  const bool replay_flags =
      flags.replay_speed.has_value() || flags.replay_skip_malformed.has_value();
  if (replay_flags && c->source_case() != v1::DaemonConfig::kReplay) {
    return Invalid(flags.replay_speed.has_value() ? "--replay-speed" : "--replay-skip-malformed",
                   "needs a replay (--replay FILE)");
  }
  switch (c->source_case()) {
    case v1::DaemonConfig::kReplay:
      return ValidateReplay(c, at, flags);
    case v1::DaemonConfig::kSim:
      return ValidateSim(c, at, flags);
    case v1::DaemonConfig::kRobot:
      return ValidateRobot(c, at);
    case v1::DaemonConfig::kNone:
    case v1::DaemonConfig::SOURCE_NOT_SET:
      return absl::OkStatus();
  }
  return absl::OkStatus();
}

// A component's check failed with "path: what" (path inside its block):
// the error names the block's field and where the file set it.
absl::Status InBlock(const v1::DaemonConfig& c, const Locator& at, const char* block,
                     const absl::Status& s) {
  const std::string message(s.message());
  const size_t colon = message.find(':');
  const size_t space = message.find(' ');
  std::string path = block;
  std::string what = message;
  if (colon != std::string::npos && (space == std::string::npos || colon < space)) {
    path = absl::StrCat(block, ".", message.substr(0, colon));
    what = message.substr(colon + 1);
    if (!what.empty() && what[0] == ' ') what.erase(0, 1);
  } else if (space != std::string::npos && message.find('.') < space) {
    // "teaching.max_mask_fraction must be ..."
    path = absl::StrCat(block, ".", message.substr(0, space));
    what = message.substr(space + 1);
  }
  return Invalid(at.Where(c, path), what);
}

// Validates the option blocks with the components' own checks. The blocks
// stay as written (unset localizer fields keep following the mapping
// block); EffectiveConfigText shows the values.
absl::Status ValidateOptions(v1::DaemonConfig* c, const Locator& at) {
  absl::StatusOr<mapping::MapBuilderOptions> mapping = convert::ToMapBuilderOptions(c->mapping());
  if (!mapping.ok()) return InBlock(*c, at, "mapping", mapping.status());
  absl::StatusOr<mapping::LocalizerOptions> localizer =
      convert::ToLocalizerOptions(c->localizer(), *mapping);
  if (!localizer.ok()) return InBlock(*c, at, "localizer", localizer.status());
  absl::StatusOr<navgraph::NavGraphOptions> navgraph = convert::ToNavGraphOptions(c->navgraph());
  if (!navgraph.ok()) return InBlock(*c, at, "navgraph", navgraph.status());
  absl::StatusOr<runtime::ObjectPipelineOptions> detector =
      convert::ToObjectPipelineOptions(c->detector());
  if (!detector.ok()) return InBlock(*c, at, "detector", detector.status());
  absl::StatusOr<runtime::NavigatorOptions> navigator = convert::ToNavigatorOptions(c->navigator());
  if (!navigator.ok()) return InBlock(*c, at, "navigator", navigator.status());
  absl::StatusOr<runtime::SearchTaskOptions> search =
      convert::ToSearchTaskOptions(c->search(), *detector);
  if (!search.ok()) return InBlock(*c, at, "search", search.status());
  return absl::OkStatus();
}

absl::Status ValidateAndFill(v1::DaemonConfig* c, const Locator& at, const FlagOverrides& flags) {
  const auto flag = FlagName;
  if (!c->has_listen()) c->set_listen("127.0.0.1:50051");
  SEEKMAP_RETURN_IF_ERROR(CheckAddress(
      at.Where(*c, "listen", flag(flags.listen.has_value(), "--listen")), c->listen(), true));
  if (!c->has_rest_listen()) c->set_rest_listen("127.0.0.1:8080");
  if (c->rest_listen() != "off") {
    SEEKMAP_RETURN_IF_ERROR(CheckAddress(
        at.Where(*c, "rest_listen", flag(flags.rest_listen.has_value(), "--rest-listen")),
        c->rest_listen(), false));
  }
  if (!c->has_state_dir()) c->set_state_dir("/var/lib/seekmap");
  if (c->state_dir().empty()) {
    return Invalid(at.Where(*c, "state_dir", flag(flags.state_dir.has_value(), "--state-dir")),
                   "must not be empty");
  }
  if (!c->has_max_request_bytes()) c->set_max_request_bytes(16 * kMiB);
  SEEKMAP_RETURN_IF_ERROR(
      CheckRange(at.Where(*c, "max_request_bytes"), c->max_request_bytes(), 1024, 256 * kMiB));
  if (!c->has_max_response_bytes()) c->set_max_response_bytes(64 * kMiB);
  SEEKMAP_RETURN_IF_ERROR(
      CheckRange(at.Where(*c, "max_response_bytes"), c->max_response_bytes(), 1024, 256 * kMiB));
  if (!c->has_rest_threads()) c->set_rest_threads(4);
  SEEKMAP_RETURN_IF_ERROR(CheckRange(at.Where(*c, "rest_threads"), c->rest_threads(), 1, 64));
  if (!c->has_shutdown_grace_ms()) c->set_shutdown_grace_ms(3000);
  SEEKMAP_RETURN_IF_ERROR(
      CheckRange(at.Where(*c, "shutdown_grace_ms"), c->shutdown_grace_ms(), 0, 4000));
  if (!c->has_command_timeout_ms()) c->set_command_timeout_ms(2000);
  SEEKMAP_RETURN_IF_ERROR(
      CheckRange(at.Where(*c, "command_timeout_ms"), c->command_timeout_ms(), 10, 60000));

  if (!c->has_slam_enabled()) c->set_slam_enabled(true);
  if (!c->has_extend_loaded_maps()) c->set_extend_loaded_maps(true);

  v1::LoopsConfig* loops = c->mutable_loops();
  if (!loops->has_sensor_intake_period_ms()) loops->set_sensor_intake_period_ms(10);
  SEEKMAP_RETURN_IF_ERROR(CheckRange(at.Where(*c, "loops.sensor_intake_period_ms"),
                                     loops->sensor_intake_period_ms(), 1, 10000));
  if (!loops->has_mapping_period_ms()) loops->set_mapping_period_ms(50);
  SEEKMAP_RETURN_IF_ERROR(
      CheckRange(at.Where(*c, "loops.mapping_period_ms"), loops->mapping_period_ms(), 1, 10000));
  if (!loops->has_tasks_period_ms()) loops->set_tasks_period_ms(10);
  SEEKMAP_RETURN_IF_ERROR(
      CheckRange(at.Where(*c, "loops.tasks_period_ms"), loops->tasks_period_ms(), 1, 10000));
  if (!loops->has_stall_timeout_ms()) loops->set_stall_timeout_ms(1000);
  const uint32_t slowest = std::max(
      {loops->sensor_intake_period_ms(), loops->mapping_period_ms(), loops->tasks_period_ms()});
  if (loops->stall_timeout_ms() < 2 * slowest || loops->stall_timeout_ms() > 600000) {
    return Invalid(at.Where(*c, "loops.stall_timeout_ms"),
                   absl::StrCat("must be at least twice the longest loop period (", 2 * slowest,
                                ") and at most 600000, got ", loops->stall_timeout_ms()));
  }
  if (!loops->has_realtime_priority()) loops->set_realtime_priority(0);
  SEEKMAP_RETURN_IF_ERROR(
      CheckRange(at.Where(*c, "loops.realtime_priority"), loops->realtime_priority(), 0, 99));

  SEEKMAP_RETURN_IF_ERROR(ValidateSource(c, at, flags));
  return ValidateOptions(c, at);
}

// The source flags: --replay FILE wins; otherwise --no-sim means no source;
// the simulator's and the replay's own flags then apply to their blocks
// (ValidateSource refuses them for another source).
void ApplyOverrides(const FlagOverrides& f, v1::DaemonConfig* c) {
  if (f.listen) c->set_listen(*f.listen);
  if (f.rest_listen) c->set_rest_listen(*f.rest_listen);
  if (f.state_dir) c->set_state_dir(*f.state_dir);
  if (f.replay_file) {
    c->mutable_replay()->set_file(*f.replay_file);
  } else if (f.no_sim.value_or(false)) {
    c->mutable_none();
  }
  if (c->has_replay()) {
    if (f.replay_speed) c->mutable_replay()->set_speed(*f.replay_speed);
    if (f.replay_skip_malformed) c->mutable_replay()->set_skip_malformed(*f.replay_skip_malformed);
  }
  if (c->source_case() == v1::DaemonConfig::kSim ||
      c->source_case() == v1::DaemonConfig::SOURCE_NOT_SET) {
    if (f.sim_floor_plan) c->mutable_sim()->set_floor_plan(*f.sim_floor_plan);
    if (f.sim_speed) c->mutable_sim()->set_speed(*f.sim_speed);
    if (f.sim_photos) c->mutable_sim()->mutable_scene()->set_photos_dir(*f.sim_photos);
  }
}

}  // namespace

absl::StatusOr<v1::DaemonConfig> ParseConfig(const std::string& text,
                                             const std::string& source_name,
                                             const FlagOverrides& overrides) {
  v1::DaemonConfig config;
  TextFormat::Parser parser;
  CollectFirstError errors;
  TextFormat::ParseInfoTree tree;
  parser.RecordErrorsTo(&errors);
  parser.WriteLocationsTo(&tree);
  if (!parser.ParseFromString(text, &config)) {
    return absl::InvalidArgumentError(absl::StrCat(source_name, ":", errors.line_ + 1, ":",
                                                   errors.column_ + 1, ": ", errors.error));
  }
  ApplyOverrides(overrides, &config);
  const Locator at(&tree, source_name);
  absl::Status valid = ValidateAndFill(&config, at, overrides);
  if (!valid.ok()) return valid;
  return config;
}

absl::StatusOr<v1::DaemonConfig> LoadConfig(const std::string& path, bool must_exist,
                                            const FlagOverrides& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    if (err == ENOENT && !must_exist) return ParseConfig("", "(defaults)", overrides);
    return absl::NotFoundError(
        absl::StrCat("cannot read configuration ", path, ": ", std::strerror(err)));
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) {
    return absl::DataLossError(absl::StrCat("error reading configuration ", path));
  }
  return ParseConfig(buffer.str(), path, overrides);
}

ComponentOptions ComponentOptionsOf(const v1::DaemonConfig& config) {
  // The blocks were validated by ParseConfig.
  const runtime::RuntimeOptions runtime = convert::ToRuntimeOptions(config);
  ComponentOptions out;
  out.mapping = runtime.mapper.mapping;
  out.localizer = runtime.mapper.localizer;
  out.navgraph = runtime.mapper.navgraph;
  absl::StatusOr<runtime::ObjectPipelineOptions> detector =
      convert::ToObjectPipelineOptions(config.detector());
  SEEKMAP_CHECK_OK(detector.status());
  out.detector = *std::move(detector);
  out.navigator = runtime.navigator;
  out.search = runtime.search;
  return out;
}

std::string EffectiveConfigText(const v1::DaemonConfig& config) {
  v1::DaemonConfig effective = config;
  const ComponentOptions options = ComponentOptionsOf(config);
  *effective.mutable_mapping() = convert::ToProto(options.mapping);
  *effective.mutable_localizer() = convert::ToProto(options.localizer);
  *effective.mutable_navgraph() = convert::ToProto(options.navgraph);
  *effective.mutable_detector() = convert::ToProto(options.detector);
  *effective.mutable_navigator() = convert::ToProto(options.navigator);
  *effective.mutable_search() = convert::ToProto(options.search);
  std::string text;
  TextFormat::Printer printer;
  printer.PrintToString(effective, &text);
  return text;
}

std::string DefaultConfigText() {
  auto config = ParseConfig("", "(defaults)", FlagOverrides{});
  SEEKMAP_CHECK_OK(config.status());
  return EffectiveConfigText(*config);
}

}  // namespace seekmap::config
