#include "daemon/config.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "google/protobuf/io/tokenizer.h"
#include "google/protobuf/text_format.h"

namespace seekmap::daemon {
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
        const auto loc = tree->GetLocation(field, -1);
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

#define SEEKMAP_CHECK_OK(expr) \
  do {                         \
    absl::Status _st = (expr); \
    if (!_st.ok()) return _st; \
  } while (0)

absl::Status ValidateAndFill(v1::DaemonConfig* c, const Locator& at, const FlagOverrides& flags) {
  const auto flag = [](bool from_flag, const char* name) {
    return from_flag ? std::string(name) : std::string();
  };
  if (!c->has_listen()) c->set_listen("127.0.0.1:50051");
  SEEKMAP_CHECK_OK(CheckAddress(at.Where(*c, "listen", flag(flags.listen.has_value(), "--listen")),
                                c->listen(), true));
  if (!c->has_rest_listen()) c->set_rest_listen("127.0.0.1:8080");
  if (c->rest_listen() != "off") {
    SEEKMAP_CHECK_OK(CheckAddress(
        at.Where(*c, "rest_listen", flag(flags.rest_listen.has_value(), "--rest-listen")),
        c->rest_listen(), false));
  }
  if (!c->has_state_dir()) c->set_state_dir("/var/lib/seekmap");
  if (c->state_dir().empty()) {
    return Invalid(at.Where(*c, "state_dir", flag(flags.state_dir.has_value(), "--state-dir")),
                   "must not be empty");
  }
  if (!c->has_max_request_bytes()) c->set_max_request_bytes(16 * kMiB);
  SEEKMAP_CHECK_OK(
      CheckRange(at.Where(*c, "max_request_bytes"), c->max_request_bytes(), 1024, 256 * kMiB));
  if (!c->has_max_response_bytes()) c->set_max_response_bytes(64 * kMiB);
  SEEKMAP_CHECK_OK(
      CheckRange(at.Where(*c, "max_response_bytes"), c->max_response_bytes(), 1024, 256 * kMiB));
  if (!c->has_rest_threads()) c->set_rest_threads(4);
  SEEKMAP_CHECK_OK(CheckRange(at.Where(*c, "rest_threads"), c->rest_threads(), 1, 64));
  if (!c->has_shutdown_grace_ms()) c->set_shutdown_grace_ms(3000);
  SEEKMAP_CHECK_OK(CheckRange(at.Where(*c, "shutdown_grace_ms"), c->shutdown_grace_ms(), 0, 4000));
  if (!c->has_command_timeout_ms()) c->set_command_timeout_ms(2000);
  SEEKMAP_CHECK_OK(
      CheckRange(at.Where(*c, "command_timeout_ms"), c->command_timeout_ms(), 10, 60000));

  if (!c->has_slam_enabled()) c->set_slam_enabled(true);

  v1::LoopsConfig* loops = c->mutable_loops();
  if (!loops->has_sensor_intake_period_ms()) loops->set_sensor_intake_period_ms(10);
  SEEKMAP_CHECK_OK(CheckRange(at.Where(*c, "loops.sensor_intake_period_ms"),
                              loops->sensor_intake_period_ms(), 1, 10000));
  if (!loops->has_mapping_period_ms()) loops->set_mapping_period_ms(50);
  SEEKMAP_CHECK_OK(
      CheckRange(at.Where(*c, "loops.mapping_period_ms"), loops->mapping_period_ms(), 1, 10000));
  if (!loops->has_stall_timeout_ms()) loops->set_stall_timeout_ms(1000);
  const uint32_t slowest = std::max(loops->sensor_intake_period_ms(), loops->mapping_period_ms());
  if (loops->stall_timeout_ms() < 2 * slowest || loops->stall_timeout_ms() > 600000) {
    return Invalid(at.Where(*c, "loops.stall_timeout_ms"),
                   absl::StrCat("must be at least twice the longest loop period (", 2 * slowest,
                                ") and at most 600000, got ", loops->stall_timeout_ms()));
  }
  if (!loops->has_realtime_priority()) loops->set_realtime_priority(0);
  SEEKMAP_CHECK_OK(
      CheckRange(at.Where(*c, "loops.realtime_priority"), loops->realtime_priority(), 0, 99));

  v1::ReplayConfig* replay = c->mutable_replay();
  if (!replay->has_file()) replay->set_file("");
  if (!replay->has_speed()) replay->set_speed(1.0);
  const std::string speed_at =
      at.Where(*c, "replay.speed", flag(flags.replay_speed.has_value(), "--replay-speed"));
  if (!std::isfinite(replay->speed()) || replay->speed() < 0.0 || replay->speed() > 1000.0) {
    return Invalid(speed_at, absl::StrCat("must be in 0..1000 (0 = as fast as possible), got ",
                                          replay->speed()));
  }
  if (!replay->has_skip_malformed()) replay->set_skip_malformed(false);

  v1::SimulatorConfig* sim = c->mutable_sim();
  if (!sim->has_enabled()) sim->set_enabled(true);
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
        at.Where(*c, "sim.speed", flag(flags.sim_speed.has_value(), "--sim-speed")),
        absl::StrCat("must be in 0..1000 (0 = as fast as possible), got ", sim->speed()));
  }
  if (!sim->has_seed()) sim->set_seed(1);
  return absl::OkStatus();
}

void ApplyOverrides(const FlagOverrides& f, v1::DaemonConfig* c) {
  if (f.listen) c->set_listen(*f.listen);
  if (f.rest_listen) c->set_rest_listen(*f.rest_listen);
  if (f.state_dir) c->set_state_dir(*f.state_dir);
  if (f.replay_file) c->mutable_replay()->set_file(*f.replay_file);
  if (f.replay_speed) c->mutable_replay()->set_speed(*f.replay_speed);
  if (f.replay_skip_malformed) c->mutable_replay()->set_skip_malformed(*f.replay_skip_malformed);
  if (f.sim_enabled) c->mutable_sim()->set_enabled(*f.sim_enabled);
  if (f.sim_floor_plan) c->mutable_sim()->set_floor_plan(*f.sim_floor_plan);
  if (f.sim_speed) c->mutable_sim()->set_speed(*f.sim_speed);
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

std::string DefaultConfigText() {
  auto config = ParseConfig("", "(defaults)", FlagOverrides{});
  std::string text;
  TextFormat::Printer printer;
  printer.PrintToString(*config, &text);
  return text;
}

}  // namespace seekmap::daemon
