#include "core/navigation/path_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <queue>
#include <utility>

#include "absl/strings/str_format.h"

namespace seekmap::navigation {

using navgraph::NavGraph;
using navgraph::Node;
using navgraph::NodeId;

GridClearance::GridClearance(const mapping::OccupancyGrid& grid, double radius_m,
                             int occupied_percent)
    : radius_m_(radius_m),
      outside_clearance_m_(radius_m),
      resolution_m_(grid.resolution_m),
      origin_x_(grid.origin.x()),
      origin_y_(grid.origin.y()),
      width_(grid.width),
      height_(grid.height) {
  if (width_ <= 0 || height_ <= 0) return;
  // Padded by one cell: outside the grid is unknown, not an obstacle.
  cv::Mat free_mask(height_ + 2, width_ + 2, CV_8U, cv::Scalar(255));
  known_.assign(static_cast<size_t>(width_) * height_, 0);
  for (int j = 0; j < height_; ++j) {
    for (int i = 0; i < width_; ++i) {
      const int8_t v = grid.at(i, j);
      free_mask.at<uint8_t>(j + 1, i + 1) = v < occupied_percent ? 255 : 0;
      known_[static_cast<size_t>(j) * width_ + i] = v >= 0;
    }
  }
  cv::Mat distance;
  cv::distanceTransform(free_mask, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  clearance_m_.assign(static_cast<size_t>(width_) * height_, 0.0f);
  for (int j = 0; j < height_; ++j) {
    for (int i = 0; i < width_; ++i) {
      const float d = distance.at<float>(j + 1, i + 1);
      if (d > 0.0f) {
        clearance_m_[static_cast<size_t>(j) * width_ + i] =
            static_cast<float>((d - 0.5) * resolution_m_);
      }
    }
  }
}

double GridClearance::ClearanceAt(double x_m, double y_m) const {
  const int i = static_cast<int>(std::floor((x_m - origin_x_) / resolution_m_));
  const int j = static_cast<int>(std::floor((y_m - origin_y_) / resolution_m_));
  if (i < 0 || j < 0 || i >= width_ || j >= height_) return outside_clearance_m_;
  return clearance_m_[static_cast<size_t>(j) * width_ + i];
}

bool GridClearance::Known(double x_m, double y_m) const {
  const int i = static_cast<int>(std::floor((x_m - origin_x_) / resolution_m_));
  const int j = static_cast<int>(std::floor((y_m - origin_y_) / resolution_m_));
  if (i < 0 || j < 0 || i >= width_ || j >= height_) return false;
  return known_[static_cast<size_t>(j) * width_ + i] != 0;
}

bool GridClearance::SegmentFree(double x0_m, double y0_m, double x1_m, double y1_m) const {
  const double length = std::hypot(x1_m - x0_m, y1_m - y0_m);
  const int steps = std::max(1, static_cast<int>(std::ceil(length / (0.5 * resolution_m_))));
  // Near the start, when it is itself tight, the clearance may not fall
  // below the start's (a robot may leave a tight spot, not go deeper).
  const double slack = 0.5 * resolution_m_;
  const double end0 = std::min(radius_m_, ClearanceAt(x0_m, y0_m) - slack);
  for (int k = 0; k <= steps; ++k) {
    const double f = static_cast<double>(k) / steps;
    const double x = x0_m + f * (x1_m - x0_m), y = y0_m + f * (y1_m - y0_m);
    const bool near0 = f * length < radius_m_, near1 = (1.0 - f) * length < radius_m_;
    double required = radius_m_;
    if (near0) required = std::min(required, end0);
    if (ClearanceAt(x, y) < std::max(0.0, required)) return false;
    if (!near0 && !near1 && !Known(x, y)) return false;
  }
  return true;
}

namespace {

double Distance(const Node& a, const Node& b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }

// The nodes in straight free reach of (x, y), nearest first, at most n:
// from (x, y) to them, or (to_point) from them to (x, y).
std::vector<NodeId> InReach(const NavGraph& graph, double x, double y, int n, bool to_point,
                            const SegmentFreeFn& segment_free) {
  std::vector<std::pair<double, NodeId>> by_distance;
  for (const Node& node : graph.nodes()) {
    by_distance.emplace_back(std::hypot(node.x_m - x, node.y_m - y), node.id);
  }
  std::sort(by_distance.begin(), by_distance.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<NodeId> out;
  for (const auto& [d, id] : by_distance) {
    if (static_cast<int>(out.size()) >= n) break;
    const Node& node = graph.node(id);
    if (to_point ? segment_free(node.x_m, node.y_m, x, y)
                 : segment_free(x, y, node.x_m, node.y_m)) {
      out.push_back(id);
    }
  }
  return out;
}

}  // namespace

absl::StatusOr<Path> PlanPath(const NavGraph& graph, double start_x_m, double start_y_m,
                              double goal_x_m, double goal_y_m, const SegmentFreeFn& segment_free,
                              const PlannerOptions& options) {
  Path path;
  path.waypoints.push_back({start_x_m, start_y_m, NodeId()});
  // Straight there when nothing is in the way.
  if (segment_free(start_x_m, start_y_m, goal_x_m, goal_y_m)) {
    path.waypoints.push_back({goal_x_m, goal_y_m, NodeId()});
    path.length_m = std::hypot(goal_x_m - start_x_m, goal_y_m - start_y_m);
    return path;
  }
  const std::vector<NodeId> entries =
      InReach(graph, start_x_m, start_y_m, options.entry_candidates, false, segment_free);
  if (entries.empty()) {
    return absl::NotFoundError(absl::StrFormat(
        "no graph node is in free reach of the start (%.2f, %.2f)", start_x_m, start_y_m));
  }
  const std::vector<NodeId> exits =
      InReach(graph, goal_x_m, goal_y_m, options.entry_candidates, true, segment_free);
  if (exits.empty()) {
    return absl::NotFoundError(absl::StrFormat(
        "no graph node is in free reach of the goal (%.2f, %.2f)", goal_x_m, goal_y_m));
  }
  // A* from a virtual source (edges to the entries) to a virtual sink
  // (edges from the exits), on Euclidean edge lengths.
  const size_t n = graph.nodes().size();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> cost(n, kInf);
  std::vector<int> parent(n, -1);
  std::vector<double> exit_cost(n, kInf);
  for (NodeId e : exits) {
    const Node& node = graph.node(e);
    exit_cost[e.value] = std::hypot(node.x_m - goal_x_m, node.y_m - goal_y_m);
  }
  auto heuristic = [&](const Node& node) {
    return std::hypot(node.x_m - goal_x_m, node.y_m - goal_y_m);
  };
  using Entry = std::pair<double, int>;  // (f, node)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  for (NodeId e : entries) {
    const Node& node = graph.node(e);
    const double c = std::hypot(node.x_m - start_x_m, node.y_m - start_y_m);
    if (c < cost[e.value]) {
      cost[e.value] = c;
      open.push({c + heuristic(node), static_cast<int>(e.value)});
    }
  }
  double best_total = kInf;
  int best_exit = -1;
  std::vector<bool> closed(n, false);
  while (!open.empty()) {
    const auto [f, u] = open.top();
    open.pop();
    if (closed[u]) continue;
    if (f >= best_total) break;
    closed[u] = true;
    if (exit_cost[u] < kInf && cost[u] + exit_cost[u] < best_total) {
      best_total = cost[u] + exit_cost[u];
      best_exit = u;
    }
    const Node& from = graph.nodes()[u];
    for (navgraph::EdgeId e : graph.incident(from.id)) {
      const NodeId v = graph.Other(e, from.id);
      const Node& to = graph.node(v);
      const double c = cost[u] + Distance(from, to);
      if (c < cost[v.value]) {
        cost[v.value] = c;
        parent[v.value] = u;
        open.push({c + heuristic(to), static_cast<int>(v.value)});
      }
    }
  }
  if (best_exit < 0) {
    return absl::NotFoundError(absl::StrFormat(
        "the graph does not connect node %d (near the start) to node %d (near the goal)",
        static_cast<int>(entries.front().value), static_cast<int>(exits.front().value)));
  }
  std::vector<Waypoint> chain;
  for (int v = best_exit; v >= 0; v = parent[v]) {
    const Node& node = graph.nodes()[v];
    chain.push_back({node.x_m, node.y_m, node.id});
  }
  std::reverse(chain.begin(), chain.end());
  for (const Waypoint& w : chain) path.waypoints.push_back(w);
  path.waypoints.push_back({goal_x_m, goal_y_m, NodeId()});
  if (options.shortcut) {
    // Greedy: from each kept waypoint, the farthest later one in free reach.
    std::vector<Waypoint> kept = {path.waypoints.front()};
    size_t i = 0;
    while (i + 1 < path.waypoints.size()) {
      size_t j = path.waypoints.size() - 1;
      while (j > i + 1 && !segment_free(path.waypoints[i].x_m, path.waypoints[i].y_m,
                                        path.waypoints[j].x_m, path.waypoints[j].y_m)) {
        --j;
      }
      kept.push_back(path.waypoints[j]);
      i = j;
    }
    path.waypoints = std::move(kept);
  }
  for (size_t k = 1; k < path.waypoints.size(); ++k) {
    path.length_m += std::hypot(path.waypoints[k].x_m - path.waypoints[k - 1].x_m,
                                path.waypoints[k].y_m - path.waypoints[k - 1].y_m);
  }
  return path;
}

}  // namespace seekmap::navigation
