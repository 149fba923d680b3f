#ifndef SEEKMAP_DAEMON_CONFIG_H_
#define SEEKMAP_DAEMON_CONFIG_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "seekmap/v1/daemon_config.pb.h"

namespace seekmap::daemon {

// Command-line overrides; a set field wins over the configuration file.
struct FlagOverrides {
  std::optional<std::string> listen;
  std::optional<std::string> rest_listen;
  std::optional<std::string> state_dir;
  std::optional<std::string> replay_file;
  std::optional<double> replay_speed;
  std::optional<bool> replay_skip_malformed;
  std::optional<bool> sim_enabled;
  std::optional<std::string> sim_floor_plan;
  std::optional<double> sim_speed;
};

// Default configuration file; a missing default file is not an error.
inline constexpr const char* kDefaultConfigPath = "/etc/seekmap/seekmapd.conf";

// Parses `text` (protobuf text format) as a DaemonConfig, applies
// `overrides`, validates every field and fills unset fields with their
// defaults. Errors name the source and line, and the field:
// "seekmapd.conf:12: loops.mapping_period_ms: must be in 1..10000, got 0";
// errors in overrides name the flag ("--replay-speed: ...").
absl::StatusOr<v1::DaemonConfig> ParseConfig(const std::string& text,
                                             const std::string& source_name,
                                             const FlagOverrides& overrides);

// Reads and parses the file at `path`. When `must_exist` is false and the
// file does not exist, the defaults (plus overrides) are used.
absl::StatusOr<v1::DaemonConfig> LoadConfig(const std::string& path, bool must_exist,
                                            const FlagOverrides& overrides);

// The configuration with every default filled in, as text format with a
// comment per field; `seekmapd --print-default-config` prints it.
std::string DefaultConfigText();

}  // namespace seekmap::daemon

#endif  // SEEKMAP_DAEMON_CONFIG_H_
