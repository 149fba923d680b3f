#include "core/search/search_plan.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"

namespace seekmap::search {

using navgraph::NavGraph;
using navgraph::Node;
using navgraph::NodeId;
using navgraph::RoomId;

std::vector<SearchStop> PlanStops(const NavGraph& graph, const navgraph::RoomPartition& partition,
                                  const std::vector<RoomId>& rooms, double x_m, double y_m) {
  const absl::flat_hash_set<RoomId> wanted(rooms.begin(), rooms.end());
  std::vector<SearchStop> candidates;
  for (const navgraph::Room& room : partition.rooms) {
    if (!wanted.empty() && !wanted.contains(room.id)) continue;
    std::vector<SearchStop> kept;
    double best_far = -1.0;
    SearchStop farthest;
    for (NodeId id : room.nodes) {
      const Node& node = graph.node(id);
      if (node.IsDoor()) continue;
      bool next_to_door = false;
      double door_distance = std::numeric_limits<double>::infinity();
      for (navgraph::EdgeId e : graph.incident(id)) {
        if (graph.node(graph.Other(e, id)).IsDoor()) next_to_door = true;
      }
      for (NodeId door : room.doors) {
        const Node& d = graph.node(door);
        door_distance = std::min(door_distance, std::hypot(d.x_m - node.x_m, d.y_m - node.y_m));
      }
      const SearchStop stop{id, node.x_m, node.y_m, room.id};
      if (!next_to_door) kept.push_back(stop);
      if (door_distance > best_far) {
        best_far = door_distance;
        farthest = stop;
      }
    }
    if (kept.empty() && best_far >= 0.0) kept.push_back(farthest);
    candidates.insert(candidates.end(), kept.begin(), kept.end());
  }
  // Greedy nearest neighbour from the robot.
  std::vector<SearchStop> out;
  double cx = x_m, cy = y_m;
  while (!candidates.empty()) {
    size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < candidates.size(); ++i) {
      const double d = std::hypot(candidates[i].x_m - cx, candidates[i].y_m - cy);
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    out.push_back(candidates[best]);
    cx = candidates[best].x_m;
    cy = candidates[best].y_m;
    candidates.erase(candidates.begin() + static_cast<std::ptrdiff_t>(best));
  }
  return out;
}

absl::Status ScheduleOptions::Validate() const {
  if (headings < 1 || headings > 16) {
    return absl::InvalidArgumentError(absl::StrCat("headings: must be in [1, 16], got ", headings));
  }
  if (pans < 1 || pans > 32) {
    return absl::InvalidArgumentError(absl::StrCat("pans: must be in [1, 32], got ", pans));
  }
  if (!std::isfinite(pan_span_rad) || pan_span_rad < 0.0 || pan_span_rad > 2 * M_PI) {
    return absl::InvalidArgumentError(
        absl::StrCat("pan_span_rad: must be in [0, 2 pi], got ", pan_span_rad));
  }
  if (!std::isfinite(tilt_rad) || std::abs(tilt_rad) > M_PI / 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("tilt_rad: must be in [-pi/2, pi/2], got ", tilt_rad));
  }
  return absl::OkStatus();
}

std::vector<ViewDirection> SeedSchedule(double heading_rad, const ScheduleOptions& options) {
  std::vector<ViewDirection> out;
  for (int h = 0; h < options.headings; ++h) {
    const double heading =
        std::remainder(heading_rad + 2.0 * M_PI * h / options.headings, 2 * M_PI);
    for (int p = 0; p < options.pans; ++p) {
      const double pan = options.pans == 1 ? 0.0
                                           : -options.pan_span_rad / 2 +
                                                 options.pan_span_rad * p / (options.pans - 1);
      out.push_back({heading, pan, options.tilt_rad});
    }
  }
  return out;
}

}  // namespace seekmap::search
