// Reads planar pose graphs in g2o text form, for tests and solver
// benchmarks on real graphs (`seekmap-eval slam --graph-out FILE` writes
// them; the public SLAM data sets of Carlone et al. use the same records).
//
// One record per line, fields separated by spaces or tabs:
//   VERTEX_SE2 id x y theta
//   FIX id
//   EDGE_SE2 from to dx dy dtheta I11 I12 I13 I22 I23 I33
//   EDGE_SE2_HUBER from to dx dy dtheta I11 I12 I13 I22 I23 I33 scale
// x, y in metres, angles in radians; the edge measures the pose of `to` in
// the frame of `from`, with the upper triangle of its 3x3 information
// (x, y, theta; in the frame of `from`). EDGE_SE2_HUBER puts the edge under
// a Huber loss of `scale` in whitened units (RobustLoss). Empty lines and
// lines starting with '#' are skipped; any other record is an error.
//
// Vertex ids must be 0, 1, 2, ... in file order (so that they equal the
// NodeIds of an empty PoseGraphOptimizer the graph is loaded into); edges
// and FIX records may come before or after the vertices they name.
#ifndef SEEKMAP_CORE_POSE_GRAPH_TESTING_G2O_GRAPH_H_
#define SEEKMAP_CORE_POSE_GRAPH_TESTING_G2O_GRAPH_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/rigid2.h"
#include "core/pose_graph/pose_graph_optimizer.h"

namespace seekmap::pose_graph::testing {

struct G2oGraph {
  // Initial estimate of node i, as written (theta not wrapped).
  std::vector<Rigid2> initial;
  // In file order; every one passes PoseGraphOptimizer::AddConstraint()'s
  // checks (known, distinct nodes; finite values; symmetric positive
  // semi-definite information; positive loss scale).
  std::vector<Constraint> constraints;
  // The FIX records in file order, without duplicates. May be empty (the
  // optimizer then holds node 0 fixed).
  std::vector<NodeId> fixed;
};

// Parses `text`. Errors are InvalidArgument with "`source_name`:LINE: what
// was wrong" (LINE counts from 1).
absl::StatusOr<G2oGraph> ParseG2oGraph(std::string_view text, std::string_view source_name);

// Reads and parses the file at `path`; NotFound (or another errno status)
// when it cannot be read.
absl::StatusOr<G2oGraph> ReadG2oGraph(const std::string& path);

// Adds the nodes (at `initial`), the constraints and the fixed flags to an
// empty optimizer.
void LoadInto(const G2oGraph& graph, PoseGraphOptimizer* optimizer);

}  // namespace seekmap::pose_graph::testing

#endif  // SEEKMAP_CORE_POSE_GRAPH_TESTING_G2O_GRAPH_H_
