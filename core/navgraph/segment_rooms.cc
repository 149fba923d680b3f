#include "core/navgraph/segment_rooms.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "core/common/check.h"
#include "core/navgraph/wall_frame.h"

namespace seekmap::navgraph {
namespace {

absl::flat_hash_set<int32_t> IdSet(const std::vector<RoomId>& rooms) {
  absl::flat_hash_set<int32_t> s;
  for (RoomId r : rooms) s.insert(r.value);
  return s;
}

// The layout room of each cell of `grid` (-1 = none), the layout having
// been found on frame.grid().
std::vector<int32_t> LayoutRoomPerCell(const FreeSpaceGrid& grid, const WallFrame& frame,
                                       const WallLayout& layout) {
  std::vector<int32_t> out(static_cast<size_t>(grid.width) * grid.height, -1);
  const int nx = static_cast<int>(layout.xs.size()) - 1,
            ny = static_cast<int>(layout.ys.size()) - 1;
  if (nx <= 0 || ny <= 0) return out;
  const FreeSpaceGrid& fg = frame.grid();
  for (int cy = 0; cy < grid.height; ++cy) {
    for (int cx = 0; cx < grid.width; ++cx) {
      const Eigen::Vector2d p = frame.ToFrame(grid.CellCentre(cx, cy));
      const int fx = fg.CellX(p.x()), fy = fg.CellY(p.y());
      if (!fg.InBounds(fx, fy)) continue;
      const int i = static_cast<int>(std::upper_bound(layout.xs.begin(), layout.xs.end(), fx) -
                                     layout.xs.begin()) -
                    1;
      const int j = static_cast<int>(std::upper_bound(layout.ys.begin(), layout.ys.end(), fy) -
                                     layout.ys.begin()) -
                    1;
      if (i < 0 || j < 0 || i >= nx || j >= ny) continue;
      out[static_cast<size_t>(cy) * grid.width + cx] = layout.room[j * nx + i];
    }
  }
  return out;
}

// Cell labels and polygons of the rooms in `to` take their new ids (the
// extra-room list is the caller's).
void RenameRooms(const absl::flat_hash_map<int32_t, int32_t>& to, RoomAreas* areas) {
  if (to.empty()) return;
  for (int32_t& v : areas->labels) {
    const auto it = to.find(v);
    if (it != to.end()) v = it->second;
  }
  for (RoomPolygon& polygon : areas->polygons) {
    const auto it = to.find(polygon.room.value);
    if (it != to.end()) polygon.room = RoomId(it->second);
  }
}

}  // namespace

void KeepExtraRoomIds(const RoomAreas& previous, RoomAreas* areas) {
  int32_t next_id = std::max(previous.next_extra_room_id, kFirstExtraRoomId);
  const absl::flat_hash_set<int32_t> old_extra = IdSet(previous.extra_rooms);
  // Index of each new extra room, its cells and its overlap per old id.
  absl::flat_hash_map<int32_t, size_t> index;
  for (size_t k = 0; k < areas->extra_rooms.size(); ++k) index[areas->extra_rooms[k].value] = k;
  std::vector<int64_t> cells(areas->extra_rooms.size(), 0);
  std::vector<absl::flat_hash_map<int32_t, int64_t>> overlap(areas->extra_rooms.size());
  for (int cy = 0; cy < areas->height; ++cy) {
    for (int cx = 0; cx < areas->width; ++cx) {
      const auto it = index.find(areas->labels[cy * areas->width + cx]);
      if (it == index.end()) continue;
      ++cells[it->second];
      if (old_extra.empty()) continue;
      const RoomId old = previous.RoomAt(areas->origin_x_m + (cx + 0.5) * areas->resolution_m,
                                         areas->origin_y_m + (cy + 0.5) * areas->resolution_m);
      if (old.valid() && old_extra.contains(old.value)) ++overlap[it->second][old.value];
    }
  }
  // Candidates (overlap, old id, new room): each new room's best old room
  // if it covers more than half of it; served largest overlap first.
  std::vector<std::tuple<int64_t, int32_t, size_t>> candidates;
  for (size_t k = 0; k < overlap.size(); ++k) {
    int32_t best = 0;
    int64_t best_cells = 0;
    for (const auto& [old, count] : overlap[k]) {
      if (count > best_cells || (count == best_cells && old < best)) {
        best = old;
        best_cells = count;
      }
    }
    if (2 * best_cells > cells[k]) candidates.emplace_back(best_cells, best, k);
  }
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
    if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) > std::get<0>(b);
    return std::get<2>(a) < std::get<2>(b);
  });
  std::vector<int32_t> new_id(areas->extra_rooms.size(), 0);
  absl::flat_hash_set<int32_t> taken;
  for (const auto& [count, old, k] : candidates) {
    if (taken.insert(old).second) new_id[k] = old;
  }
  // The rest, in AssignRoomAreas' order: fresh ids.
  for (int32_t& id : new_id) {
    if (id != 0) continue;
    SEEKMAP_CHECK(next_id < INT32_MAX, "extra room ids exhausted");
    id = next_id++;
  }
  absl::flat_hash_map<int32_t, int32_t> relabel;
  for (size_t k = 0; k < new_id.size(); ++k) {
    relabel[areas->extra_rooms[k].value] = new_id[k];
    areas->extra_rooms[k] = RoomId(new_id[k]);
  }
  RenameRooms(relabel, areas);
  areas->next_extra_room_id = next_id;
}

RoomAreas ExtraRoomsOnly(const RoomAreas& areas) {
  RoomAreas out;
  out.width = areas.width;
  out.height = areas.height;
  out.resolution_m = areas.resolution_m;
  out.origin_x_m = areas.origin_x_m;
  out.origin_y_m = areas.origin_y_m;
  out.extra_rooms = areas.extra_rooms;
  out.next_extra_room_id = areas.next_extra_room_id;
  const absl::flat_hash_set<int32_t> extra = IdSet(areas.extra_rooms);
  out.labels.resize(areas.labels.size(), 0);
  for (size_t i = 0; i < areas.labels.size(); ++i) {
    if (extra.contains(areas.labels[i])) out.labels[i] = areas.labels[i];
  }
  for (const RoomPolygon& polygon : areas.polygons) {
    if (extra.contains(polygon.room.value)) out.polygons.push_back(polygon);
  }
  return out;
}

RoomSegmentation SegmentRooms(const FreeSpaceGrid& grid, NavGraph graph,
                              const RoomPartition& previous, const RoomSegmentationOptions& options,
                              const RoomAreas* previous_areas) {
  RoomSegmentation out;
  RoomAreaOptions area_options = options.areas;
  std::vector<int32_t> layout_rooms;  // per cell, for step 6
  if (options.map_cues) {
    // 1. Laser doors whose jambs are not walls.
    out.map_refuted_doors = RefuteDoorsByMap(grid, options.doorways.min_wall_m,
                                             options.doorways.min_long_wall_m, &graph);
    // 2. Cut sources, along the walls' rows and columns.
    const WallFrame frame(grid, options.wall_frame ? WallFrame::kDefaultMinAngleRad : M_PI);
    out.wall_angle_rad = frame.angle_rad();
    {
      const std::vector<DoorCut> doorways =
          frame.ToMap(FindGridDoorways(frame.grid(), options.doorways));
      out.map_doorways = static_cast<int>(doorways.size());
      area_options.map_door_cuts.insert(area_options.map_door_cuts.end(), doorways.begin(),
                                        doorways.end());
    }
    RoomAreaOptions separation_options = area_options;
    if (options.wall_gaps) {
      out.wall_gaps = frame.ToMap(FindWallGaps(frame.grid(), options.wall_gap));
      separation_options.map_door_cuts.insert(separation_options.map_door_cuts.end(),
                                              out.wall_gaps.begin(), out.wall_gaps.end());
      if (options.wall_gap_rooms_m2 > 0.0) {
        area_options.wall_cuts = out.wall_gaps;
        area_options.min_wall_room_m2 = options.wall_gap_rooms_m2;
      }
    }
    if (options.layout_rooms_m2 > 0.0) {
      const WallLayout layout = FindWallLayout(frame.grid(), options.layout);
      if (options.open_merge_m > 0.0) layout_rooms = LayoutRoomPerCell(grid, frame, layout);
      out.layout_cuts = frame.ToMap(layout.cuts);
      area_options.wall_cuts.insert(area_options.wall_cuts.end(), out.layout_cuts.begin(),
                                    out.layout_cuts.end());
      // One piece size for both kinds of wall cut: the smaller one asked for.
      area_options.min_wall_room_m2 =
          options.wall_gaps && options.wall_gap_rooms_m2 > 0.0
              ? std::min(options.wall_gap_rooms_m2, options.layout_rooms_m2)
              : options.layout_rooms_m2;
    }
    // 3. Laser doors one can walk around with all cuts in place.
    if (options.refute_unseparating_doors) {
      out.map_refuted_doors += RefuteDoorsNotSeparating(grid, separation_options, &graph);
    }
  }
  // 4., 5.
  out.partition = PartitionRooms(graph, previous);
  out.areas = AssignRoomAreas(grid, graph, out.partition, area_options);
  // 6.
  if (options.map_cues && options.open_merge_m > 0.0) {
    RoomAreaOptions cuts = area_options;
    cuts.map_door_cuts.insert(cuts.map_door_cuts.end(), area_options.wall_cuts.begin(),
                              area_options.wall_cuts.end());
    out.open_merges = MergeRoomsTouchingInTheOpen(
        grid, DoorCutMask(grid, graph, cuts), layout_rooms.empty() ? nullptr : &layout_rooms,
        options.open_merge_m, area_options.polygon_tolerance_m, &graph, &out.partition, &out.areas);
  }
  // 7.
  if (previous_areas != nullptr) KeepExtraRoomIds(*previous_areas, &out.areas);
  out.graph = std::move(graph);
  out.map_door_cuts = std::move(area_options.map_door_cuts);
  return out;
}

}  // namespace seekmap::navgraph
