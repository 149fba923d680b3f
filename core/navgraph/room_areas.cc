#include "core/navgraph/room_areas.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "core/common/check.h"
#include "opencv2/core.hpp"
#include "opencv2/imgproc.hpp"

namespace seekmap::navgraph {
namespace {

constexpr int kDx4[4] = {1, -1, 0, 0};
constexpr int kDy4[4] = {0, 0, 1, -1};

// Per cell (row = grid row), the Euclidean distance in cells from a free
// cell to the nearest cell that is not free, the grid's border counting as
// not free; 0 on cells that are not free.
cv::Mat Clearance(const FreeSpaceGrid& grid) {
  cv::Mat free(grid.height + 2, grid.width + 2, CV_8U, cv::Scalar(0));
  for (int y = 0; y < grid.height; ++y) {
    uint8_t* row = free.ptr<uint8_t>(y + 1);
    for (int x = 0; x < grid.width; ++x) row[x + 1] = grid.free[y * grid.width + x] ? 255 : 0;
  }
  cv::Mat dist;
  cv::distanceTransform(free, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  return dist(cv::Rect(1, 1, grid.width, grid.height)).clone();
}

// Marks the free cells from `centre` along +-`dir` up to the first occupied
// cell (or max_len) in `cut`.
void MarkCut(const FreeSpaceGrid& grid, const Eigen::Vector2d& centre, const Eigen::Vector2d& dir,
             double max_len, std::vector<uint8_t>* cut) {
  const double step = grid.resolution_m / 3.0;
  for (int sign : {1, -1}) {
    for (double t = 0.0; t <= max_len; t += step) {
      const Eigen::Vector2d q = centre + sign * t * dir;
      const int cx = grid.CellX(q.x()), cy = grid.CellY(q.y());
      if (!grid.IsFree(cx, cy)) break;
      (*cut)[cy * grid.width + cx] = 1;
    }
  }
}

// Marks the free cells on segment a-b.
void MarkSegment(const FreeSpaceGrid& grid, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                 std::vector<uint8_t>* cut) {
  const double len = (b - a).norm();
  const double step = grid.resolution_m / 3.0;
  for (double t = 0.0; t <= len + 1e-9; t += step) {
    const Eigen::Vector2d q = len > 0 ? Eigen::Vector2d(a + (b - a) * (t / len)) : a;
    const int cx = grid.CellX(q.x()), cy = grid.CellY(q.y());
    if (grid.IsFree(cx, cy)) (*cut)[cy * grid.width + cx] = 1;
  }
}

// Rooms whose cells fall apart into several large pieces at the wall cuts:
// the largest piece keeps the id, each other piece of at least
// min_wall_room_m2 becomes an extra room (smaller ones and the cut cells
// stay).
void SplitAtWallCuts(const FreeSpaceGrid& grid, const RoomPartition& partition,
                     const RoomAreaOptions& options, RoomAreas* out) {
  const int w = grid.width;
  const size_t n = out->labels.size();
  std::vector<uint8_t> wall(n, 0);
  for (const DoorCut& c : options.wall_cuts) MarkSegment(grid, c.a, c.b, &wall);
  const int64_t min_cells = static_cast<int64_t>(
      std::ceil(options.min_wall_room_m2 / (grid.resolution_m * grid.resolution_m)));
  std::vector<int32_t> comp(n, -1);
  std::vector<std::vector<int>> pieces;
  absl::flat_hash_map<int32_t, std::vector<int>> by_room;  // room -> large pieces
  for (size_t s = 0; s < n; ++s) {
    const int32_t room = out->labels[s];
    if (room <= 0 || wall[s] || comp[s] >= 0) continue;
    const int c = static_cast<int>(pieces.size());
    pieces.emplace_back(1, static_cast<int>(s));
    comp[s] = c;
    std::vector<int>& cells = pieces.back();
    for (size_t k = 0; k < cells.size(); ++k) {
      const int i = cells[k];
      const int cx = i % w, cy = i / w;
      for (int d = 0; d < 4; ++d) {
        const int nx = cx + kDx4[d], ny = cy + kDy4[d];
        if (!grid.InBounds(nx, ny)) continue;
        const int j = ny * w + nx;
        if (comp[j] >= 0 || wall[j] || out->labels[j] != room) continue;
        comp[j] = c;
        cells.push_back(j);
      }
    }
    if (static_cast<int64_t>(cells.size()) >= min_cells) by_room[room].push_back(c);
  }
  int32_t next_id = std::max<int32_t>(partition.next_room_id, 1);
  for (const Room& r : partition.rooms) next_id = std::max(next_id, r.id.value + 1);
  for (RoomId r : out->extra_rooms) next_id = std::max(next_id, r.value + 1);
  std::vector<int32_t> rooms;
  for (const auto& [room, list] : by_room) {
    if (list.size() >= 2) rooms.push_back(room);
  }
  std::sort(rooms.begin(), rooms.end());
  for (int32_t room : rooms) {
    std::vector<int> list = by_room[room];
    std::sort(list.begin(), list.end(), [&](int a, int b) {
      return pieces[a].size() != pieces[b].size() ? pieces[a].size() > pieces[b].size() : a < b;
    });
    for (size_t k = 1; k < list.size(); ++k) {
      out->extra_rooms.push_back(RoomId(next_id));
      for (int i : pieces[list[k]]) out->labels[i] = next_id;
      ++next_id;
    }
  }
}

}  // namespace

int FreeSpaceGrid::CellX(double x_m) const {
  return static_cast<int>(std::floor((x_m - origin_x_m) / resolution_m));
}
int FreeSpaceGrid::CellY(double y_m) const {
  return static_cast<int>(std::floor((y_m - origin_y_m) / resolution_m));
}

RoomId RoomAreas::RoomAt(double x_m, double y_m) const {
  const int cx = static_cast<int>(std::floor((x_m - origin_x_m) / resolution_m));
  const int cy = static_cast<int>(std::floor((y_m - origin_y_m) / resolution_m));
  if (cx < 0 || cy < 0 || cx >= width || cy >= height) return RoomId();
  const int32_t v = labels[cy * width + cx];
  return v > 0 ? RoomId(v) : RoomId();
}

RoomId RoomAreas::RoomSeenFrom(double x_m, double y_m, double from_x_m, double from_y_m) const {
  const double length = std::hypot(from_x_m - x_m, from_y_m - y_m);
  const int steps = static_cast<int>(std::ceil(length / (0.5 * resolution_m)));
  for (int i = 0; i <= steps; ++i) {
    const double t = steps == 0 ? 0.0 : static_cast<double>(i) / steps;
    const RoomId room = RoomAt(x_m + t * (from_x_m - x_m), y_m + t * (from_y_m - y_m));
    if (room.valid()) return room;
  }
  return RoomId();
}

int64_t RoomAreas::AreaCells(RoomId room) const {
  return std::count(labels.begin(), labels.end(), room.value);
}

std::vector<uint8_t> DoorCutMask(const FreeSpaceGrid& grid, const NavGraph& graph,
                                 const RoomAreaOptions& options) {
  std::vector<uint8_t> cut(static_cast<size_t>(grid.width) * grid.height, 0);
  for (const Node& d : graph.nodes()) {
    if (!d.IsDoor()) continue;
    Eigen::Vector2d dir(d.door.bx_m - d.door.ax_m, d.door.by_m - d.door.ay_m);
    if (dir.norm() < 1e-9) continue;
    MarkCut(grid, {d.x_m, d.y_m}, dir.normalized(), options.max_cut_half_length_m, &cut);
  }
  for (const DoorCut& c : options.map_door_cuts) MarkSegment(grid, c.a, c.b, &cut);
  return cut;
}

int RefuteDoorsNotSeparating(const FreeSpaceGrid& grid, const RoomAreaOptions& options,
                             NavGraph* graph) {
  const int w = grid.width, h = grid.height;
  const size_t n = static_cast<size_t>(w) * h;
  if (n == 0) return 0;
  const std::vector<uint8_t> cut = DoorCutMask(grid, *graph, options);
  std::vector<int32_t> comp(n, -1);
  int32_t count = 0;
  std::vector<int> stack;
  for (size_t s = 0; s < n; ++s) {
    if (comp[s] >= 0 || !grid.free[s] || cut[s]) continue;
    comp[s] = count;
    stack.assign(1, static_cast<int>(s));
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int cx = i % w, cy = i / w;
      for (int k = 0; k < 4; ++k) {
        const int nx = cx + kDx4[k], ny = cy + kDy4[k];
        if (!grid.IsFree(nx, ny)) continue;
        const int j = ny * w + nx;
        if (comp[j] >= 0 || cut[j]) continue;
        comp[j] = count;
        stack.push_back(j);
      }
    }
    ++count;
  }
  auto comp_at = [&](const Eigen::Vector2d& q) {
    const int cx = grid.CellX(q.x()), cy = grid.CellY(q.y());
    return grid.IsFree(cx, cy) ? comp[cy * w + cx] : -1;
  };
  int refuted = 0;
  for (const Node& d : graph->nodes()) {
    if (!d.IsDoor()) continue;
    const Eigen::Vector2d along(d.door.bx_m - d.door.ax_m, d.door.by_m - d.door.ay_m);
    if (along.norm() < 1e-9) continue;
    const Eigen::Vector2d normal = Eigen::Vector2d(-along.y(), along.x()).normalized();
    const Eigen::Vector2d c(d.x_m, d.y_m);
    const int32_t a = comp_at(c + 0.3 * normal), b = comp_at(c - 0.3 * normal);
    if (a >= 0 && a == b) {
      graph->mutable_node(d.id).kind = NodeKind::kFalseDoor;
      ++refuted;
    }
  }
  return refuted;
}

void ComputeRoomPolygons(const FreeSpaceGrid& grid, double tolerance_m, RoomAreas* areas) {
  const int w = grid.width, h = grid.height;
  areas->polygons.clear();
  if (w == 0 || h == 0) return;
  absl::flat_hash_map<int32_t, int> seen;
  std::vector<int32_t> ids;
  for (int32_t v : areas->labels) {
    if (v > 0 && seen.emplace(v, 0).second) ids.push_back(v);
  }
  std::sort(ids.begin(), ids.end());
  cv::Mat mask(h, w, CV_8U);
  const double eps_px = tolerance_m / grid.resolution_m;
  for (int32_t id : ids) {
    for (int y = 0; y < h; ++y) {
      uint8_t* row = mask.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) row[x] = areas->labels[y * w + x] == id ? 255 : 0;
    }
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    for (const std::vector<cv::Point>& contour : contours) {
      std::vector<cv::Point> simple;
      cv::approxPolyDP(contour, simple, eps_px, true);
      RoomPolygon polygon;
      polygon.room = RoomId(id);
      for (const cv::Point& p : simple) {
        polygon.vertices_m.emplace_back(grid.origin_x_m + (p.x + 0.5) * grid.resolution_m,
                                        grid.origin_y_m + (p.y + 0.5) * grid.resolution_m);
      }
      areas->polygons.push_back(std::move(polygon));
    }
  }
}

RoomAreas AssignRoomAreas(const FreeSpaceGrid& grid, const NavGraph& graph,
                          const RoomPartition& partition, const RoomAreaOptions& options) {
  const int w = grid.width, h = grid.height;
  const size_t n = static_cast<size_t>(w) * h;
  RoomAreas out;
  out.width = w;
  out.height = h;
  out.resolution_m = grid.resolution_m;
  out.origin_x_m = grid.origin_x_m;
  out.origin_y_m = grid.origin_y_m;
  out.labels.assign(n, 0);
  if (n == 0) return out;

  const std::vector<uint8_t> cut = DoorCutMask(grid, graph, options);

  // Seeded BFS over free, uncut cells.
  std::deque<int> queue;
  for (const Node& node : graph.nodes()) {
    const RoomId room = partition.RoomOfNode(node.id);
    if (!room.valid()) continue;
    const int cx = grid.CellX(node.x_m), cy = grid.CellY(node.y_m);
    if (!grid.IsFree(cx, cy)) continue;
    const int i = cy * w + cx;
    if (cut[i] || out.labels[i] != 0) continue;
    out.labels[i] = room.value;
    queue.push_back(i);
  }
  auto flood = [&](bool cross_cuts) {
    while (!queue.empty()) {
      const int i = queue.front();
      queue.pop_front();
      const int cx = i % w, cy = i / w;
      for (int k = 0; k < 4; ++k) {
        const int nx = cx + kDx4[k], ny = cy + kDy4[k];
        if (!grid.IsFree(nx, ny)) continue;
        const int j = ny * w + nx;
        if (out.labels[j] != 0 || (!cross_cuts && cut[j])) continue;
        out.labels[j] = out.labels[i];
        queue.push_back(j);
      }
    }
  };
  flood(false);

  if (!options.map_door_cuts.empty()) {
    // Components of free, uncut cells; split rooms spanning several, give
    // unseeded ones their own id.
    std::vector<int32_t> comp(n, -1);
    std::vector<int64_t> comp_size;
    std::vector<int> stack;
    for (size_t s = 0; s < n; ++s) {
      if (comp[s] >= 0 || !grid.free[s] || cut[s]) continue;
      const int32_t c = static_cast<int32_t>(comp_size.size());
      comp_size.push_back(0);
      comp[s] = c;
      stack.assign(1, static_cast<int>(s));
      while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        ++comp_size[c];
        const int cx = i % w, cy = i / w;
        for (int k = 0; k < 4; ++k) {
          const int nx = cx + kDx4[k], ny = cy + kDy4[k];
          if (!grid.IsFree(nx, ny)) continue;
          const int j = ny * w + nx;
          if (comp[j] >= 0 || cut[j]) continue;
          comp[j] = c;
          stack.push_back(j);
        }
      }
    }
    // Cells per (room, component).
    absl::flat_hash_map<int64_t, int64_t> cells;
    for (size_t i = 0; i < n; ++i) {
      if (comp[i] >= 0 && out.labels[i] > 0) {
        ++cells[(static_cast<int64_t>(out.labels[i]) << 32) | comp[i]];
      }
    }
    absl::flat_hash_map<int32_t, int32_t> largest;  // room -> component
    absl::flat_hash_map<int32_t, int64_t> largest_cells;
    for (const auto& [key, count] : cells) {
      const int32_t room = static_cast<int32_t>(key >> 32);
      const int32_t c = static_cast<int32_t>(key & 0xffffffff);
      auto it = largest_cells.find(room);
      if (it == largest_cells.end() || count > it->second ||
          (count == it->second && c < largest[room])) {
        largest_cells[room] = count;
        largest[room] = c;
      }
    }
    // Components holding some room's largest piece: a piece of another room
    // there is not closed off by the cuts, it only met that room by
    // distance; with closed_pieces_only it stays with its own room.
    absl::flat_hash_set<int32_t> main_components;
    if (options.closed_pieces_only) {
      for (const auto& [room, c] : largest) main_components.insert(c);
    }
    int32_t next_id = std::max<int32_t>(partition.next_room_id, 1);
    for (const Room& r : partition.rooms) next_id = std::max(next_id, r.id.value + 1);
    absl::flat_hash_map<int64_t, int32_t> relabel;  // (room, comp) -> new id
    std::vector<int32_t> unseeded_id(comp_size.size(), 0);
    for (size_t i = 0; i < n; ++i) {
      if (comp[i] < 0) continue;
      const int32_t c = comp[i];
      if (static_cast<double>(comp_size[c]) * grid.resolution_m * grid.resolution_m <
          options.min_cue_room_m2) {
        continue;
      }
      if (out.labels[i] == 0) {
        if (unseeded_id[c] == 0) {
          unseeded_id[c] = next_id++;
          out.extra_rooms.push_back(RoomId(unseeded_id[c]));
        }
        out.labels[i] = unseeded_id[c];
        continue;
      }
      const int32_t room = out.labels[i];
      if (largest[room] == c || main_components.contains(c)) continue;
      const int64_t key = (static_cast<int64_t>(room) << 32) | c;
      auto it = relabel.find(key);
      if (it == relabel.end()) {
        it = relabel.emplace(key, next_id++).first;
        out.extra_rooms.push_back(RoomId(it->second));
      }
      out.labels[i] = it->second;
    }
  }

  // Leftovers (cut cells, unreached pockets) join the nearest labelled cell.
  for (size_t i = 0; i < n; ++i) {
    if (out.labels[i] != 0) queue.push_back(static_cast<int>(i));
  }
  flood(true);

  if (!options.wall_cuts.empty()) SplitAtWallCuts(grid, partition, options, &out);

  // Free space no node reaches at all (never visited, cut off by walls):
  // each component of at least min_extra_room_cells is a room of its own.
  {
    int32_t next_id = std::max<int32_t>(partition.next_room_id, 1);
    for (const Room& r : partition.rooms) next_id = std::max(next_id, r.id.value + 1);
    for (RoomId r : out.extra_rooms) next_id = std::max(next_id, r.value + 1);
    std::vector<int> component;
    cv::Mat clearance;  // computed on first need
    for (size_t s = 0; s < n; ++s) {
      if (!grid.free[s] || out.labels[s] != 0) continue;
      component.assign(1, static_cast<int>(s));
      out.labels[s] = -1;
      for (size_t k = 0; k < component.size(); ++k) {
        const int i = component[k];
        const int cx = i % w, cy = i / w;
        for (int d = 0; d < 4; ++d) {
          const int nx = cx + kDx4[d], ny = cy + kDy4[d];
          if (!grid.IsFree(nx, ny) || out.labels[ny * w + nx] != 0) continue;
          out.labels[ny * w + nx] = -1;
          component.push_back(ny * w + nx);
        }
      }
      bool keep = static_cast<int64_t>(component.size()) >= options.min_extra_room_cells;
      if (keep && options.min_extra_room_clearance_m > 0.0) {
        if (clearance.empty()) clearance = Clearance(grid);
        const float need =
            static_cast<float>(options.min_extra_room_clearance_m / grid.resolution_m);
        keep = std::any_of(component.begin(), component.end(),
                           [&](int i) { return clearance.at<float>(i / w, i % w) >= need; });
      }
      if (keep) out.extra_rooms.push_back(RoomId(next_id));
      for (int i : component) out.labels[i] = keep ? next_id : 0;
      if (keep) ++next_id;
    }
  }

  ComputeRoomPolygons(grid, options.polygon_tolerance_m, &out);
  return out;
}

int MergeRoomsTouchingInTheOpen(const FreeSpaceGrid& grid, const std::vector<uint8_t>& cut,
                                const std::vector<int32_t>* region, double min_open_m,
                                double polygon_tolerance_m, NavGraph* graph,
                                RoomPartition* partition, RoomAreas* areas) {
  const int w = grid.width, h = grid.height;
  const size_t n = static_cast<size_t>(w) * h;
  SEEKMAP_CHECK(areas->labels.size() == n && cut.size() == n, "grid, cut and areas differ in size");
  SEEKMAP_CHECK(region == nullptr || region->size() == n, "region and grid differ in size");
  if (n == 0 || min_open_m <= 0.0) return 0;
  const int64_t min_edges = static_cast<int64_t>(std::ceil(min_open_m / grid.resolution_m - 1e-9));
  // Union-find over room ids; the root of a set is its smallest id.
  absl::flat_hash_map<int32_t, int32_t> parent;
  auto find = [&](int32_t v) {
    int32_t root = v;
    for (auto it = parent.find(root); it != parent.end() && it->second != root;
         it = parent.find(root)) {
      root = it->second;
    }
    for (auto it = parent.find(v); it != parent.end() && it->second != root; it = parent.find(v)) {
      v = std::exchange(it->second, root);
    }
    return root;
  };
  std::vector<int32_t>& labels = areas->labels;
  int merged = 0;
  for (bool changed = true; changed;) {
    changed = false;
    absl::flat_hash_map<int64_t, int64_t> open;  // (smaller, larger) -> edges
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const size_t i = static_cast<size_t>(y) * w + x;
        const int32_t a = labels[i];
        if (a <= 0 || cut[i]) continue;
        for (const size_t j : {i + 1, i + w}) {
          if ((j == i + 1 && x + 1 >= w) || (j == i + w && y + 1 >= h)) continue;
          const int32_t b = labels[j];
          if (b <= 0 || b == a || cut[j]) continue;
          if (region != nullptr && ((*region)[i] < 0 || (*region)[i] != (*region)[j])) continue;
          ++open[(static_cast<int64_t>(std::min(a, b)) << 32) | std::max(a, b)];
        }
      }
    }
    // In id order, so that the hash map's order does not matter.
    std::vector<std::pair<int64_t, int64_t>> pairs(open.begin(), open.end());
    std::sort(pairs.begin(), pairs.end());
    for (const auto& [key, edges] : pairs) {
      if (edges < min_edges) continue;
      const int32_t a = find(static_cast<int32_t>(key >> 32));
      const int32_t b = find(static_cast<int32_t>(key & 0xffffffff));
      if (a == b) continue;
      parent[std::max(a, b)] = std::min(a, b);
      ++merged;
      changed = true;
    }
    if (changed) {
      for (int32_t& v : labels) {
        if (v > 0) v = find(v);
      }
    }
  }
  if (merged == 0) return 0;

  // The partition: rooms into their set's room; doors inside a set are false.
  for (const Node& d : graph->nodes()) {
    if (!d.IsDoor()) continue;
    // Between two rooms or more before, all in one set now.
    int32_t first = 0, root = 0;
    bool between = false, inside = true;
    for (EdgeId e : graph->incident(d.id)) {
      const RoomId r = partition->RoomOfNode(graph->Other(e, d.id));
      if (!r.valid()) continue;
      if (first == 0) {
        first = r.value;
        root = find(r.value);
      } else {
        between = between || r.value != first;
        inside = inside && find(r.value) == root;
      }
    }
    if (!between || !inside) continue;
    graph->mutable_node(d.id).kind = NodeKind::kFalseDoor;
    if (static_cast<size_t>(d.id.value) < partition->room_of_node.size()) {
      partition->room_of_node[d.id.value] = RoomId(root);
    }
  }
  std::map<int32_t, Room> rooms;
  for (Room& room : partition->rooms) {
    const int32_t root = find(room.id.value);
    Room& into = rooms[root];
    into.id = RoomId(root);
    into.nodes.insert(into.nodes.end(), room.nodes.begin(), room.nodes.end());
    into.doors.insert(into.doors.end(), room.doors.begin(), room.doors.end());
  }
  partition->rooms.clear();
  for (auto& [id, room] : rooms) {
    std::vector<NodeId> doors;
    for (NodeId d : room.doors) {
      if (graph->node(d).IsDoor()) {
        doors.push_back(d);
      } else {
        room.nodes.push_back(d);
      }
    }
    room.doors = std::move(doors);
    for (std::vector<NodeId>* list : {&room.nodes, &room.doors}) {
      std::sort(list->begin(), list->end());
      list->erase(std::unique(list->begin(), list->end()), list->end());
    }
    partition->rooms.push_back(std::move(room));
  }
  for (RoomId& r : partition->room_of_node) {
    if (r.valid()) r = RoomId(find(r.value));
  }
  std::vector<RoomId> extra;
  for (RoomId r : areas->extra_rooms) {
    if (find(r.value) == r.value) extra.push_back(r);
  }
  areas->extra_rooms = std::move(extra);
  ComputeRoomPolygons(grid, polygon_tolerance_m, areas);
  return merged;
}

}  // namespace seekmap::navgraph
