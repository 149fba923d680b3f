#include "core/pose_graph/testing/synthetic_graph.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <utility>

namespace seekmap::pose_graph::testing {
namespace {}  // namespace

SyntheticGraph MakeManhattanGraph(const SyntheticGraphOptions& options) {
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double world = options.world_size_meters > 0.0
                           ? options.world_size_meters
                           : std::ceil(std::sqrt(options.num_nodes / 4.0));
  const double information_xy =
      1.0 / (options.translation_sigma_meters * options.translation_sigma_meters);
  const double information_theta =
      1.0 / (options.rotation_sigma_radians * options.rotation_sigma_radians);
  auto noisy = [&](const Rigid2& truth) {
    return truth * Rigid2{options.translation_sigma_meters * normal(rng),
                          options.translation_sigma_meters * normal(rng),
                          options.rotation_sigma_radians * normal(rng)};
  };
  auto make_constraint = [&](int from, int to, const Rigid2& measurement) {
    Constraint c;
    c.from = NodeId{from};
    c.to = NodeId{to};
    c.measurement = measurement;
    c.information = Eigen::Vector3d(information_xy, information_xy, information_theta).asDiagonal();
    return c;
  };

  SyntheticGraph graph;
  graph.ground_truth.push_back(Rigid2{0.0, 0.0, 0.0});
  graph.initial.push_back(graph.ground_truth.front());
  for (int i = 1; i < options.num_nodes; ++i) {
    const Rigid2& last = graph.ground_truth.back();
    double turn = 0.0;
    if (uniform(rng) < options.turn_probability) turn = uniform(rng) < 0.5 ? M_PI_2 : -M_PI_2;
    Rigid2 next = last * Rigid2{0.0, 0.0, turn} * Rigid2{1.0, 0.0, 0.0};
    // Turn around at the border of the world.
    if (std::abs(next.x) > world / 2 || std::abs(next.y) > world / 2) {
      next = last * Rigid2{0.0, 0.0, M_PI} * Rigid2{1.0, 0.0, 0.0};
    }
    const Rigid2 motion = Between(last, next);
    const Rigid2 measured = noisy(motion);
    graph.ground_truth.push_back(next);
    graph.initial.push_back(graph.initial.back() * measured);
    graph.constraints.push_back(make_constraint(i - 1, i, measured));
  }
  // Loop closures via a hash of unit cells.
  std::map<std::pair<int, int>, std::vector<int>> cells;
  auto cell_of = [](const Rigid2& p) {
    return std::pair<int, int>{static_cast<int>(std::floor(p.x)),
                               static_cast<int>(std::floor(p.y))};
  };
  const int reach = static_cast<int>(std::ceil(options.loop_closure_radius_meters));
  std::vector<int> candidates;
  for (int i = 0; i < options.num_nodes; ++i) {
    const Rigid2& p = graph.ground_truth[i];
    const auto [cx, cy] = cell_of(p);
    candidates.clear();
    for (int dx = -reach; dx <= reach; ++dx) {
      for (int dy = -reach; dy <= reach; ++dy) {
        auto it = cells.find({cx + dx, cy + dy});
        if (it == cells.end()) continue;
        for (int j : it->second) {
          if (j >= i - 1) continue;
          const double d = std::hypot(graph.ground_truth[j].x - p.x, graph.ground_truth[j].y - p.y);
          if (d <= options.loop_closure_radius_meters) candidates.push_back(j);
        }
      }
    }
    std::shuffle(candidates.begin(), candidates.end(), rng);
    const int n = std::min<int>(candidates.size(), options.max_loop_closures_per_node);
    for (int k = 0; k < n; ++k) {
      const int j = candidates[k];
      graph.constraints.push_back(make_constraint(j, i, noisy(Between(graph.ground_truth[j], p))));
    }
    cells[{cx, cy}].push_back(i);
  }
  return graph;
}

SubmapGraph MakeSubmapGraph(const SubmapGraphOptions& options) {
  SyntheticGraphOptions walk_options = options.trajectory;
  walk_options.max_loop_closures_per_node = 0;
  const SyntheticGraph walk = MakeManhattanGraph(walk_options);
  const SyntheticGraphOptions& o = options.trajectory;
  std::mt19937 rng(o.seed + 1);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double information_xy = 1.0 / (o.translation_sigma_meters * o.translation_sigma_meters);
  const double information_theta = 1.0 / (o.rotation_sigma_radians * o.rotation_sigma_radians);
  auto noisy = [&](const Rigid2& truth) {
    return truth * Rigid2{o.translation_sigma_meters * normal(rng),
                          o.translation_sigma_meters * normal(rng),
                          o.rotation_sigma_radians * normal(rng)};
  };
  SubmapGraph result;
  SyntheticGraph& g = result.graph;
  auto add_constraint = [&](int from, int to, const Rigid2& measurement) {
    Constraint c;
    c.from = NodeId{from};
    c.to = NodeId{to};
    c.measurement = measurement;
    c.information = Eigen::Vector3d(information_xy, information_xy, information_theta).asDiagonal();
    g.constraints.push_back(c);
  };
  std::vector<int> submaps;       // Node index of each submap origin.
  std::vector<int> walk_to_node;  // Walk index -> node index.
  for (int i = 0; i < o.num_nodes; ++i) {
    if (i % options.nodes_per_submap == 0) {
      // The submap origin coincides with the trajectory pose starting it;
      // its initial estimate is the dead-reckoned one.
      submaps.push_back(static_cast<int>(g.ground_truth.size()));
      g.ground_truth.push_back(walk.ground_truth[i]);
      g.initial.push_back(walk.initial[i]);
      result.is_submap.push_back(true);
    }
    const int node = static_cast<int>(g.ground_truth.size());
    walk_to_node.push_back(node);
    g.ground_truth.push_back(walk.ground_truth[i]);
    g.initial.push_back(walk.initial[i]);
    result.is_submap.push_back(false);
    if (i > 0) add_constraint(walk_to_node[i - 1], node, walk.constraints[i - 1].measurement);
    // Insertion into the current and the previous submap.
    const int first = std::max<int>(0, static_cast<int>(submaps.size()) - 2);
    for (size_t s = first; s < submaps.size(); ++s) {
      add_constraint(submaps[s], node,
                     noisy(Between(g.ground_truth[submaps[s]], g.ground_truth[node])));
    }
    // Loop closures to older submaps nearby.
    std::vector<int> candidates;
    for (int s = 0; s < first; ++s) {
      const Rigid2& origin = g.ground_truth[submaps[s]];
      if (std::hypot(origin.x - g.ground_truth[node].x, origin.y - g.ground_truth[node].y) <=
          options.loop_closure_radius_meters) {
        candidates.push_back(submaps[s]);
      }
    }
    std::shuffle(candidates.begin(), candidates.end(), rng);
    const int n = std::min<int>(candidates.size(), o.max_loop_closures_per_node);
    for (int k = 0; k < n; ++k) {
      add_constraint(candidates[k], node,
                     noisy(Between(g.ground_truth[candidates[k]], g.ground_truth[node])));
    }
  }
  return result;
}

void LoadInto(const SyntheticGraph& graph, PoseGraphOptimizer* optimizer) {
  for (const Rigid2& p : graph.initial) optimizer->AddNode(p);
  for (const Constraint& c : graph.constraints) optimizer->AddConstraint(c);
  optimizer->SetFixed(NodeId{0}, true);
}

double PositionRmse(const PoseGraphOptimizer& optimizer, const std::vector<Rigid2>& ground_truth) {
  double sum = 0.0;
  for (size_t i = 0; i < ground_truth.size(); ++i) {
    const Rigid2& p = optimizer.pose(NodeId{static_cast<int64_t>(i)});
    sum += std::pow(p.x - ground_truth[i].x, 2) + std::pow(p.y - ground_truth[i].y, 2);
  }
  return std::sqrt(sum / ground_truth.size());
}

}  // namespace seekmap::pose_graph::testing
