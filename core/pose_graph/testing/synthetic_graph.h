// Seeded synthetic pose graphs for tests and benchmarks: a random walk on a
// unit grid ("Manhattan world", after the M3500 set of Olson et al., "Fast
// iterative optimization of pose graphs with poor initial estimates", ICRA
// 2006) with noisy odometry and loop closures to earlier nearby poses.
#ifndef SEEKMAP_CORE_POSE_GRAPH_TESTING_SYNTHETIC_GRAPH_H_
#define SEEKMAP_CORE_POSE_GRAPH_TESTING_SYNTHETIC_GRAPH_H_

#include <cstdint>
#include <vector>

#include "core/common/rigid2.h"
#include "core/pose_graph/pose_graph_optimizer.h"

namespace seekmap::pose_graph::testing {

struct SyntheticGraphOptions {
  int num_nodes = 500;
  // Side of the square the walk stays in; 0 = ceil(sqrt(num_nodes / 4)), so
  // that each grid cell is visited about four times.
  double world_size_meters = 0.0;
  // Probability of a 90 degree turn at each step.
  double turn_probability = 0.2;
  // Standard deviations of every measurement (odometry and loop closures),
  // applied in the frame of the first node.
  double translation_sigma_meters = 0.02;
  double rotation_sigma_radians = 0.005;
  // Loop closures connect a node to earlier (non-adjacent) nodes whose true
  // positions lie within this radius, at most this many per node.
  double loop_closure_radius_meters = 1.5;
  int max_loop_closures_per_node = 6;
  uint32_t seed = 42;
};

struct SyntheticGraph {
  std::vector<Rigid2> ground_truth;
  // Dead reckoning: the noisy odometry integrated from ground_truth[0].
  std::vector<Rigid2> initial;
  // Constraints between node indices (NodeId values equal indices when
  // loaded into an empty optimizer); odometry first, in node order.
  std::vector<Constraint> constraints;
};

SyntheticGraph MakeManhattanGraph(const SyntheticGraphOptions& options);

// A Cartographer-style graph (Hess et al., "Real-Time Loop Closure in 2D
// LIDAR SLAM", ICRA 2016, sec. V): the trajectory of MakeManhattanGraph()
// plus one submap origin node every `nodes_per_submap` trajectory nodes;
// every trajectory node is inserted into the two most recent submaps (two
// constraints), consecutive trajectory nodes keep their odometry
// constraint, and loop closures connect nodes to older submaps whose origin
// lies within `loop_closure_radius_meters` (at most
// `max_loop_closures_per_node`). Node indices: trajectory nodes and submaps
// interleaved in creation order; `is_submap[i]` tells which.
struct SubmapGraphOptions {
  SyntheticGraphOptions trajectory;
  int nodes_per_submap = 45;
  double loop_closure_radius_meters = 6.0;
};
struct SubmapGraph {
  SyntheticGraph graph;
  std::vector<bool> is_submap;
};
SubmapGraph MakeSubmapGraph(const SubmapGraphOptions& options);

// Adds the nodes (at `initial`) and constraints to an empty optimizer and
// fixes node 0.
void LoadInto(const SyntheticGraph& graph, PoseGraphOptimizer* optimizer);

// Root mean square of the position error against ground truth, metres.
double PositionRmse(const PoseGraphOptimizer& optimizer, const std::vector<Rigid2>& ground_truth);

}  // namespace seekmap::pose_graph::testing

#endif  // SEEKMAP_CORE_POSE_GRAPH_TESTING_SYNTHETIC_GRAPH_H_
