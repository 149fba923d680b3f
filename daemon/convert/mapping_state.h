#ifndef SEEKMAP_DAEMON_CONVERT_MAPPING_STATE_H_
#define SEEKMAP_DAEMON_CONVERT_MAPPING_STATE_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "daemon/runtime/mapper.h"

namespace seekmap::convert {

// Storage format of runtime::MappingState (the blob of a stored map,
// seekmap.v1.MappingState). Version 2 adds the navigation graph, version 3
// the SLAM map; older blobs still load (with an empty graph, without a SLAM
// map).
inline constexpr uint32_t kMappingFormatVersion = 3;

// The state as a blob of kMappingFormatVersion; the runtime-only parts
// (localizer, generation) are not stored.
std::string SerializeMappingState(const runtime::MappingState& state);

// FailedPrecondition for an unknown version or a corrupt blob, naming what
// is corrupt. An empty blob of version 0 (a map that was never saved) gives
// an empty state. The restored graph builder gets `nav_options`.
absl::StatusOr<runtime::MappingState> ParseMappingState(
    uint32_t format_version, const std::string& blob, const navgraph::NavGraphOptions& nav_options);

}  // namespace seekmap::convert

#endif  // SEEKMAP_DAEMON_CONVERT_MAPPING_STATE_H_
