#ifndef SEEKMAP_CORE_MAPPING_LOOP_CLOSURE_VERIFICATION_H_
#define SEEKMAP_CORE_MAPPING_LOOP_CLOSURE_VERIFICATION_H_

#include <cmath>
#include <string>
#include <vector>

#include "core/common/rigid2.h"

namespace seekmap::mapping {

// How a loop-closure candidate (a branch-and-bound match of a node against
// a finished submap) is checked before it may bend the map, and how an
// accepted one is checked again after each optimisation. In repetitive
// buildings a good-looking match is not a correct one (the office next
// door, the parallel corridor); each check asks whether the match agrees
// with what else is known. The measurements behind the defaults are in
// docs/slam.md ("Verified loop closures").
struct LoopClosureVerificationOptions {
  // False: every match above the matcher's min_score is a closure
  // (Cartographer's behaviour); the other fields are then unused.
  bool enabled = true;

  // 1. Drift gate. The correction a match asks for (its innovation: the
  // match against the current estimate of the node in the submap) must be
  // one that local SLAM could have drifted: within gate_sigmas of
  // sigma = base + per_metre * L, where L is the distance travelled along
  // the shortest path between the node and the submap through the
  // trajectory and the closures accepted so far. A match 3 m along a
  // corridor after 10 m of travel since the robot last saw that submap is
  // refused; the same after a 200 m loop is not.
  double drift_translation_base_m = 0.1;
  double drift_translation_per_m = 0.03;
  double drift_rotation_base_rad = 1.0 * M_PI / 180.0;
  double drift_rotation_per_m_rad = 0.1 * M_PI / 180.0;
  double gate_sigmas = 3.0;

  // 2. Corroboration. A match whose innovation exceeds these is accepted
  // only when neighbouring nodes agree: each of up to
  // `corroboration_neighbours` nodes at multiples of
  // `neighbour_step_nodes` before and after the node is refined against
  // the same submap from the pose the match predicts for it (by local
  // SLAM's relative pose); it agrees when the refinement stays within the
  // agreement tolerance and its points score at least the matcher's
  // min_score. At least `min_agreeing_neighbours` must agree.
  double immediate_translation_m = 0.3;
  double immediate_rotation_rad = 2.0 * M_PI / 180.0;
  int corroboration_neighbours = 4;
  int neighbour_step_nodes = 2;
  int min_agreeing_neighbours = 2;
  double agreement_translation_m = 0.15;
  double agreement_rotation_rad = 1.5 * M_PI / 180.0;

  // 3. After each optimisation, an accepted closure whose residual is
  // still beyond these (translation in the closure's best-constrained
  // direction) disagrees with the rest of the map: it is switched off and
  // the graph solved again without it.
  double max_residual_translation_m = 1.0;
  double max_residual_rotation_rad = 10.0 * M_PI / 180.0;

  bool IsValid(std::string* error) const;
};

// Whether `innovation` (metres, radians) is a drift local SLAM could have
// accumulated over `travel_m` metres (check 1 above).
bool WithinDriftGate(const Rigid2& innovation, double travel_m,
                     const LoopClosureVerificationOptions& options);

// Whether `innovation` is small enough to accept without corroboration.
bool IsImmediate(const Rigid2& innovation, const LoopClosureVerificationOptions& options);

// The submaps of a trajectory as a graph whose edge lengths are distances
// travelled: consecutive submaps are joined by the travel between their
// first nodes, and an accepted loop closure joins the node's submaps to the
// matched one at no length. Shortest paths give the travel L of the drift
// gate. Submap ids are dense from 0 and added in order.
class TravelGraph {
 public:
  // Adds submap `id` (== num_submaps()) whose first node was inserted after
  // `first_travel_m` metres of travel.
  void AddSubmap(int id, double first_travel_m);
  // Joins two known submaps at no length (idempotent).
  void Join(int a, int b);
  // The travel from a node at `travel_m` that belongs to `node_submaps` to
  // submap `target`: Dijkstra over the submaps (a few hundred), starting
  // at each of the node's submaps with the travel since its first node.
  double Distance(double travel_m, const std::vector<int>& node_submaps, int target) const;
  int num_submaps() const { return static_cast<int>(first_travel_m_.size()); }
  double first_travel_m(int id) const { return first_travel_m_.at(id); }

 private:
  std::vector<double> first_travel_m_;
  std::vector<std::vector<int>> joined_;  // zero-length edges per submap
};

}  // namespace seekmap::mapping

#endif  // SEEKMAP_CORE_MAPPING_LOOP_CLOSURE_VERIFICATION_H_
