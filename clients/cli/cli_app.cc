#include "clients/cli/cli_app.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <string_view>
#include <utility>

#include "clients/cli/cli_commands.h"

namespace seekmap::cli {
namespace {

enum class CommandId {
  kStatus,
  kRooms,
  kLabel,
  kUnlabel,
  kObjects,
  kObject,
  kRename,
  kDeleteObject,
  kMaps,
  kSaveMap,
  kLoadMap,
  kDeleteMap,
  kSearch,
  kSearchStatus,
  kCancelSearch,
  kWhere,
  kRoomObjects,
  kFetch,
  kHelp,
};

// Command-specific options (bit set); every other option is global.
enum CommandOption : unsigned {
  kNoOptions = 0,
  kOverwrite = 1U << 0,     // --overwrite
  kSaveImages = 1U << 1,    // --save-thumbnail FILE, --save-mask FILE
  kLookUpByName = 1U << 2,  // --name
  kRoom = 1U << 3,          // --room ROOM_ID (repeatable)
};

constexpr size_t kUnlimited = SIZE_MAX;

struct CommandSpec {
  CommandId id;
  std::string_view name;
  // Arguments and options after the name, as shown in the usage.
  std::string_view synopsis;
  // One or more lines separated by '\n'.
  std::string_view description;
  size_t min_args;
  size_t max_args;
  unsigned options;
};

constexpr std::array<CommandSpec, 19> kCommands = {{
    {CommandId::kStatus, "status", "",
     "version, uptime, active map, pose and health;\n"
     "sensor source progress; real-time loop timing",
     0, 0, kNoOptions},
    {CommandId::kRooms, "rooms", "", "list the rooms of the active map", 0, 0, kNoOptions},
    {CommandId::kLabel, "label", "ROOM_ID NAME...",
     "name a room (NAME's words are joined by spaces)", 2, kUnlimited, kNoOptions},
    {CommandId::kUnlabel, "unlabel", "ROOM_ID", "remove a room's name", 1, 1, kNoOptions},
    {CommandId::kObjects, "objects", "", "list the object models", 0, 0, kNoOptions},
    {CommandId::kObject, "object", "ID_OR_NAME [--name] [--save-thumbnail FILE] [--save-mask FILE]",
     "show one object model; a number is an id,\n"
     "anything else a name (--name: always a name);\n"
     "--save-thumbnail, --save-mask write its PNGs",
     1, 1, kSaveImages | kLookUpByName},
    {CommandId::kRename, "rename", "ID NEW_NAME...",
     "rename an object model (words joined by spaces)", 2, kUnlimited, kNoOptions},
    {CommandId::kDeleteObject, "delete-object", "ID", "delete an object model", 1, 1, kNoOptions},
    {CommandId::kMaps, "maps", "", "list the stored maps (* marks the active one)", 0, 0,
     kNoOptions},
    {CommandId::kSaveMap, "save-map", "[NAME] [--overwrite]",
     "snapshot the mapping state: without NAME into\n"
     "the active map; a new NAME creates that map\n"
     "and makes it active; an existing other map is\n"
     "replaced only with --overwrite",
     0, 1, kOverwrite},
    {CommandId::kLoadMap, "load-map", "NAME",
     "replace the mapping state with a stored map\n"
     "and make it active",
     1, 1, kNoOptions},
    {CommandId::kDeleteMap, "delete-map", "NAME",
     "delete a stored map and its room labels\n"
     "(not the active map)",
     1, 1, kNoOptions},
    {CommandId::kSearch, "search", "[--room ROOM_ID]... [NAME...]",
     "look for objects (default: every taught one)\n"
     "in rooms (default: all) and follow the search\n"
     "to its end (Ctrl-C stops following, not the search)",
     0, kUnlimited, kRoom},
    {CommandId::kSearchStatus, "search-status", "", "the current or last search", 0, 0, kNoOptions},
    {CommandId::kCancelSearch, "cancel-search", "", "cancel the running search", 0, 0, kNoOptions},
    {CommandId::kWhere, "where", "NAME...",
     "where an object is: room, position, last seen\n(NAME's words are joined by spaces)", 1,
     kUnlimited, kNoOptions},
    {CommandId::kRoomObjects, "room-objects", "ROOM_ID", "the objects placed in a room", 1, 1,
     kNoOptions},
    {CommandId::kFetch, "fetch", "[--room ROOM_ID] NAME...",
     "how to get an object (from a room): the path\n"
     "and approach pose, or the search plan there",
     1, kUnlimited, kRoom},
    {CommandId::kHelp, "help", "", "show this help", 0, kUnlimited, kNoOptions},
}};

constexpr std::string_view kHelpHint = "Run 'seekmap --help' for every command and option.\n";

const CommandSpec* FindCommand(std::string_view name) {
  for (const CommandSpec& spec : kCommands) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

std::string Synopsis(const CommandSpec& spec) {
  std::string text(spec.name);
  if (!spec.synopsis.empty()) {
    text += ' ';
    text += spec.synopsis;
  }
  return text;
}

// The parsed command line.
struct Invocation {
  bool help = false;
  bool version = false;
  bool json = false;
  std::string server;
  std::chrono::milliseconds timeout{10'000};
  // Empty when no command was given.
  std::string command;
  std::vector<std::string> args;
  // Command-specific options given, in order: (CommandOption bit, spelling).
  std::vector<std::pair<unsigned, std::string>> command_options;
  bool overwrite = false;
  bool by_name = false;
  std::string thumbnail_path;
  std::string mask_path;
  std::vector<std::string> rooms;  // --room values, unparsed
};

// Reports a command-line error and returns kExitUsage. `spec` adds the
// command's own usage line.
int UsageError(std::ostream& err, std::string_view message, const CommandSpec* spec = nullptr) {
  err << "seekmap: " << message << "\n";
  if (spec != nullptr) err << "usage: seekmap " << Synopsis(*spec) << "\n";
  err << kHelpHint;
  return kExitUsage;
}

// Parses a positive decimal seconds value ("2", "0.5") into milliseconds.
std::optional<std::chrono::milliseconds> ParseTimeout(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double seconds = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(seconds) || seconds <= 0 ||
      seconds > 365.0 * 24 * 3600) {
    return std::nullopt;
  }
  return std::chrono::milliseconds(
      std::max<int64_t>(1, static_cast<int64_t>(std::llround(seconds * 1000.0))));
}

// Parses a non-zero decimal id with nothing around it.
std::optional<uint64_t> ParseId(std::string_view text) {
  uint64_t value = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (text.empty() || ec != std::errc() || ptr != end || value == 0) return std::nullopt;
  return value;
}

bool IsAllDigits(std::string_view text) {
  return !text.empty() && text.find_first_not_of("0123456789") == std::string_view::npos;
}

std::string Join(const std::vector<std::string>& words, size_t first) {
  std::string joined;
  for (size_t i = first; i < words.size(); ++i) {
    if (i > first) joined += ' ';
    joined += words[i];
  }
  return joined;
}

// Fills `inv` from `args`. Returns kExitOk or, after reporting, kExitUsage.
// Options may appear anywhere before "--"; the first other word is the command.
int Parse(const std::vector<std::string>& args, Invocation& inv, std::ostream& err) {
  bool options_ended = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (options_ended || arg.size() < 2 || arg[0] != '-') {
      if (inv.command.empty()) {
        inv.command = arg;
      } else {
        inv.args.push_back(arg);
      }
      continue;
    }
    if (arg == "--") {
      options_ended = true;
      continue;
    }
    // "--name=value" or "--name value".
    std::string name = arg;
    std::optional<std::string> inline_value;
    if (const size_t eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      name = arg.substr(0, eq);
      inline_value = arg.substr(eq + 1);
    }
    auto take_value = [&](std::string& value) -> bool {
      if (inline_value) {
        value = *inline_value;
      } else if (i + 1 < args.size()) {
        value = args[++i];
      } else {
        UsageError(err, "option " + name + " needs a value");
        return false;
      }
      if (value.empty()) {
        UsageError(err, "option " + name + " needs a non-empty value");
        return false;
      }
      return true;
    };
    auto no_value = [&]() -> bool {
      if (inline_value) {
        UsageError(err, "option " + name + " takes no value");
        return false;
      }
      return true;
    };
    auto note_command_option = [&](unsigned option) {
      inv.command_options.emplace_back(option, name);
    };

    if (name == "-h" || name == "--help") {
      if (!no_value()) return kExitUsage;
      inv.help = true;
    } else if (name == "--version") {
      if (!no_value()) return kExitUsage;
      inv.version = true;
    } else if (name == "--json") {
      if (!no_value()) return kExitUsage;
      inv.json = true;
    } else if (name == "--server") {
      if (!take_value(inv.server)) return kExitUsage;
    } else if (name == "--timeout") {
      std::string value;
      if (!take_value(value)) return kExitUsage;
      const auto timeout = ParseTimeout(value);
      if (!timeout) {
        return UsageError(err,
                          "--timeout needs a positive number of seconds, got \"" + value + "\"");
      }
      inv.timeout = *timeout;
    } else if (name == "--overwrite") {
      if (!no_value()) return kExitUsage;
      inv.overwrite = true;
      note_command_option(kOverwrite);
    } else if (name == "--name") {
      if (!no_value()) return kExitUsage;
      inv.by_name = true;
      note_command_option(kLookUpByName);
    } else if (name == "--save-thumbnail") {
      if (!take_value(inv.thumbnail_path)) return kExitUsage;
      note_command_option(kSaveImages);
    } else if (name == "--save-mask") {
      if (!take_value(inv.mask_path)) return kExitUsage;
      note_command_option(kSaveImages);
    } else if (name == "--room") {
      std::string value;
      if (!take_value(value)) return kExitUsage;
      inv.rooms.push_back(value);
      note_command_option(kRoom);
    } else {
      return UsageError(err, "unknown option \"" + arg + "\"");
    }
  }
  return kExitOk;
}

// Runs a validated invocation of `spec`.
int Dispatch(const CommandSpec& spec, const Invocation& inv, const CliEnvironment& env,
             std::ostream& out, std::ostream& err) {
  // Validate everything before touching the network.
  std::optional<uint64_t> id;
  const bool first_arg_is_id = spec.id == CommandId::kLabel || spec.id == CommandId::kUnlabel ||
                               spec.id == CommandId::kRename ||
                               spec.id == CommandId::kDeleteObject ||
                               spec.id == CommandId::kRoomObjects;
  if (first_arg_is_id) {
    id = ParseId(inv.args[0]);
    if (!id) {
      const std::string what = spec.id == CommandId::kLabel || spec.id == CommandId::kUnlabel ||
                                       spec.id == CommandId::kRoomObjects
                                   ? "ROOM_ID"
                                   : "ID";
      return UsageError(err,
                        std::string(spec.name) + ": " + what +
                            " must be a positive integer, got \"" + inv.args[0] + "\"",
                        &spec);
    }
  }
  ObjectQuery query;
  if (spec.id == CommandId::kObject) {
    const std::string& key = inv.args[0];
    if (inv.by_name || !IsAllDigits(key)) {
      query.name = key;
    } else if (const auto object_id = ParseId(key)) {
      query.object_id = *object_id;
    } else {
      return UsageError(err,
                        "object: \"" + key +
                            "\" is not a valid object id (1 to 18446744073709551615); use "
                            "--name to look it up as a name",
                        &spec);
    }
    query.thumbnail_path = inv.thumbnail_path;
    query.mask_path = inv.mask_path;
  }

  std::vector<uint64_t> rooms;
  for (const std::string& r : inv.rooms) {
    const auto room = ParseId(r);
    if (!room) {
      return UsageError(
          err,
          std::string(spec.name) + ": --room needs a positive integer ROOM_ID, got \"" + r + "\"",
          &spec);
    }
    rooms.push_back(*room);
  }

  CommandOptions options;
  options.json = inv.json;
  options.timeout = inv.timeout;
  options.server = inv.server;
  std::shared_ptr<grpc::ChannelInterface> channel =
      env.make_channel ? env.make_channel(inv.server)
                       : grpc::CreateChannel(inv.server, grpc::InsecureChannelCredentials());
  Commands commands(channel, options, out, err);

  switch (spec.id) {
    case CommandId::kStatus:
      return commands.Status();
    case CommandId::kRooms:
      return commands.Rooms();
    case CommandId::kLabel:
      return commands.LabelRoom(*id, Join(inv.args, 1));
    case CommandId::kUnlabel:
      return commands.ClearLabel(*id);
    case CommandId::kObjects:
      return commands.Objects();
    case CommandId::kObject:
      return commands.GetObject(query);
    case CommandId::kRename:
      return commands.RenameObject(*id, Join(inv.args, 1));
    case CommandId::kDeleteObject:
      return commands.DeleteObject(*id);
    case CommandId::kMaps:
      return commands.Maps();
    case CommandId::kSaveMap:
      return commands.SaveMap(inv.args.empty() ? std::string() : inv.args[0], inv.overwrite);
    case CommandId::kLoadMap:
      return commands.LoadMap(inv.args[0]);
    case CommandId::kDeleteMap:
      return commands.DeleteMap(inv.args[0]);
    case CommandId::kSearch:
      return commands.Search(inv.args, rooms);
    case CommandId::kSearchStatus:
      return commands.SearchStatus();
    case CommandId::kCancelSearch:
      return commands.CancelSearch();
    case CommandId::kWhere:
      return commands.WhereIs(Join(inv.args, 0));
    case CommandId::kRoomObjects:
      return commands.RoomObjects(*id);
    case CommandId::kFetch:
      if (rooms.size() > 1) return UsageError(err, "fetch: at most one --room", &spec);
      return commands.FetchGoal(Join(inv.args, 0), rooms.empty() ? 0 : rooms[0]);
    case CommandId::kHelp:
      break;
  }
  out << UsageText();
  return kExitOk;
}

}  // namespace

std::string DefaultServer(const char* seekmap_server_env) {
  if (seekmap_server_env != nullptr && *seekmap_server_env != '\0') return seekmap_server_env;
  return kDefaultServer;
}

std::string UsageText() {
  constexpr size_t kCommandColumn = 31;
  std::ostringstream text;
  text << "usage: seekmap [--server ADDR] [--json] [--timeout SECONDS] COMMAND [ARGS...]\n"
          "\n"
          "Command-line client of seekmapd, the seekmap robot mapping daemon (gRPC).\n"
          "\n"
          "Commands:\n";
  for (const CommandSpec& spec : kCommands) {
    const std::string synopsis = Synopsis(spec);
    std::string_view description = spec.description;
    std::string line = "  " + synopsis;
    if (line.size() + 2 > kCommandColumn) {
      text << line << "\n";
      line.clear();
    }
    bool first = true;
    while (!description.empty() || first) {
      const size_t nl = description.find('\n');
      const std::string_view part = description.substr(0, nl);
      description = nl == std::string_view::npos ? std::string_view() : description.substr(nl + 1);
      line.resize(kCommandColumn, ' ');
      text << line << part << "\n";
      line.clear();
      first = false;
    }
  }
  text << "\n"
          "Options (anywhere on the line; \"--\" ends them):\n"
          "  --server ADDR      seekmapd's gRPC address: host:port or unix:/path\n"
          "                     (default: $SEEKMAP_SERVER, else "
       << kDefaultServer
       << ")\n"
          "  --json             print the response message as protobuf JSON\n"
          "                     (lowerCamelCase field names, defaults included)\n"
          "  --timeout SECONDS  deadline of the RPC (default: 10)\n"
          "  -h, --help         show this help\n"
          "  --version          show the client's version\n"
          "\n"
          "Exit status: 0 success, 1 RPC or file error, 2 bad command line.\n";
  return text.str();
}

int RunCli(const std::vector<std::string>& args, const CliEnvironment& env, std::ostream& out,
           std::ostream& err) {
  Invocation inv;
  inv.server = env.default_server.empty() ? kDefaultServer : env.default_server;
  if (const int rc = Parse(args, inv, err); rc != kExitOk) return rc;

  if (inv.version && !inv.help) {
    out << "seekmap " << env.version << "\n";
    return kExitOk;
  }
  if (inv.help || inv.command.empty()) {
    out << UsageText();
    return kExitOk;
  }
  const CommandSpec* spec = FindCommand(inv.command);
  if (spec == nullptr) return UsageError(err, "unknown command \"" + inv.command + "\"");
  for (const auto& [option, spelling] : inv.command_options) {
    if ((spec->options & option) == 0) {
      return UsageError(err, std::string(spec->name) + " takes no option " + spelling, spec);
    }
  }
  if (inv.args.size() < spec->min_args) {
    return UsageError(err, std::string(spec->name) + ": missing arguments", spec);
  }
  if (inv.args.size() > spec->max_args) {
    return UsageError(
        err, std::string(spec->name) + ": unexpected argument \"" + inv.args[spec->max_args] + "\"",
        spec);
  }
  return Dispatch(*spec, inv, env, out, err);
}

}  // namespace seekmap::cli
