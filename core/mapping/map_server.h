#ifndef SEEKMAP_CORE_MAPPING_MAP_SERVER_H_
#define SEEKMAP_CORE_MAPPING_MAP_SERVER_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/mapping/occupancy_grid.h"

namespace seekmap::mapping {

// ROS map_server map format (trinary mode, negate 0): an 8-bit binary PGM
// (P5) with 254 = free, 0 = occupied, 205 = unknown and image row 0 at the
// TOP of the map, plus a YAML file with `image` (relative to the YAML),
// `resolution` (m/px), `origin: [x, y, yaw]` (pose of the lower-left
// pixel), `negate`, `occupied_thresh`, `free_thresh`.
struct MapServerOptions {
  // Occupancy (0..1) above which a cell is saved as occupied (map_saver:
  // 0.65) and below which it is free (map_saver: 0.196).
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
};

struct MapServerFiles {
  std::string pgm;   // file contents, binary
  std::string yaml;  // file contents
};

// Pure encoding. `image_name` is what the YAML's `image:` says (the PGM's
// file name relative to the YAML). Cells > occupied_thresh -> 0, cells
// < free_thresh (known) -> 254, everything else (unknown too) -> 205.
MapServerFiles EncodeMapServer(const OccupancyGrid& grid, const std::string& image_name,
                               const MapServerOptions& options = {});

// Pure decoding of a trinary PGM + its YAML (as map_server reads them,
// negate 0 and 1): occupancy p = (255 - pixel) / 255 (or pixel / 255 with
// negate 1); p > occupied_thresh -> 100, p < free_thresh -> 0, else -1.
// InvalidArgument naming the field or byte offset on malformed input.
absl::StatusOr<OccupancyGrid> DecodeMapServer(const std::string& pgm, const std::string& yaml);

// Writes PREFIX.pgm and PREFIX.yaml (each to a temporary file renamed into
// place, so a reader never sees half a file). The only file I/O of
// core/mapping: a thin wrapper over EncodeMapServer for tools and the
// daemon.
absl::Status WriteMapServer(const OccupancyGrid& grid, const std::string& prefix,
                            const MapServerOptions& options = {});
// Reads PREFIX.pgm's YAML at `yaml_path` and the image it names.
absl::StatusOr<OccupancyGrid> ReadMapServer(const std::string& yaml_path);

}  // namespace seekmap::mapping

#endif  // SEEKMAP_CORE_MAPPING_MAP_SERVER_H_
