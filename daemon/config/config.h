#ifndef SEEKMAP_DAEMON_CONFIG_CONFIG_H_
#define SEEKMAP_DAEMON_CONFIG_CONFIG_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/mapping/localizer.h"
#include "core/mapping/map_builder.h"
#include "core/navgraph/nav_graph_builder.h"
#include "daemon/runtime/object_pipeline.h"
#include "daemon/runtime/tasks/navigator.h"
#include "daemon/runtime/tasks/search_task.h"
#include "seekmap/v1/daemon_config.pb.h"

namespace seekmap::config {

// Command-line overrides; a set field wins over the configuration file.
struct FlagOverrides {
  std::optional<std::string> listen;
  std::optional<std::string> rest_listen;
  std::optional<std::string> state_dir;
  std::optional<std::string> replay_file;
  std::optional<double> replay_speed;
  std::optional<bool> replay_skip_malformed;
  // --no-sim: no source unless a replay is given.
  std::optional<bool> no_sim;
  std::optional<std::string> sim_floor_plan;
  std::optional<double> sim_speed;
  // --sim-photos DIR: sim.scene.photos_dir.
  std::optional<std::string> sim_photos;
};

// Default configuration file; a missing default file is not an error.
inline constexpr const char* kDefaultConfigPath = "/etc/seekmap/seekmapd.conf";

// Parses `text` (protobuf text format) as a DaemonConfig, applies
// `overrides`, validates every field and fills unset fields with their
// defaults; the components' option blocks are checked by the components'
// own checks (and stay as written: ComponentOptionsOf applies them to the
// defaults). The source is the simulator when none is given.
// Errors name the source and line, and the field:
// "seekmapd.conf:12: loops.mapping_period_ms: must be in 1..10000, got 0",
// "seekmapd.conf:4: mapping.sampling_ratio: must be in [0, 1]";
// errors in overrides name the flag ("--replay-speed: ...").
absl::StatusOr<v1::DaemonConfig> ParseConfig(const std::string& text,
                                             const std::string& source_name,
                                             const FlagOverrides& overrides);

// Reads and parses the file at `path`. When `must_exist` is false and the
// file does not exist, the defaults (plus overrides) are used.
absl::StatusOr<v1::DaemonConfig> LoadConfig(const std::string& path, bool must_exist,
                                            const FlagOverrides& overrides);

// `config` (validated) with the option blocks' effective values filled in,
// as text format: `seekmapd --check-config` prints it.
std::string EffectiveConfigText(const v1::DaemonConfig& config);
// The same for the defaults: `seekmapd --print-default-config`.
std::string DefaultConfigText();

// The components' options of a validated configuration (from ParseConfig).
struct ComponentOptions {
  mapping::MapBuilderOptions mapping;
  mapping::LocalizerOptions localizer;
  navgraph::NavGraphOptions navgraph;
  runtime::ObjectPipelineOptions detector;
  runtime::NavigatorOptions navigator;
  runtime::SearchTaskOptions search;
};
ComponentOptions ComponentOptionsOf(const v1::DaemonConfig& config);

}  // namespace seekmap::config

#endif  // SEEKMAP_DAEMON_CONFIG_CONFIG_H_
