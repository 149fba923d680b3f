#include "core/mapping/loop_closure_verification.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

#include "core/common/check.h"

namespace seekmap::mapping {

bool LoopClosureVerificationOptions::IsValid(std::string* error) const {
  struct Field {
    const char* name;
    double value;
    bool zero_allowed;
  };
  for (const Field& f : {Field{"drift_translation_base_m", drift_translation_base_m, true},
                         Field{"drift_translation_per_m", drift_translation_per_m, true},
                         Field{"drift_rotation_base_rad", drift_rotation_base_rad, true},
                         Field{"drift_rotation_per_m_rad", drift_rotation_per_m_rad, true},
                         Field{"gate_sigmas", gate_sigmas, false},
                         Field{"immediate_translation_m", immediate_translation_m, true},
                         Field{"immediate_rotation_rad", immediate_rotation_rad, true},
                         Field{"agreement_translation_m", agreement_translation_m, false},
                         Field{"agreement_rotation_rad", agreement_rotation_rad, false},
                         Field{"max_residual_translation_m", max_residual_translation_m, false},
                         Field{"max_residual_rotation_rad", max_residual_rotation_rad, false}}) {
    if (!std::isfinite(f.value) || f.value < 0.0 || (!f.zero_allowed && f.value == 0.0)) {
      *error = std::string(f.name) +
               (f.zero_allowed ? ": must be finite and >= 0" : ": must be finite and > 0");
      return false;
    }
  }
  if (corroboration_neighbours < 0) {
    *error = "corroboration_neighbours: must be >= 0";
    return false;
  }
  if (neighbour_step_nodes < 1) {
    *error = "neighbour_step_nodes: must be >= 1";
    return false;
  }
  if (min_agreeing_neighbours < 0 || min_agreeing_neighbours > corroboration_neighbours) {
    *error = "min_agreeing_neighbours: must be in [0, corroboration_neighbours]";
    return false;
  }
  return true;
}

bool WithinDriftGate(const Rigid2& innovation, double travel_m,
                     const LoopClosureVerificationOptions& options) {
  const double translation_sigma =
      options.drift_translation_base_m + options.drift_translation_per_m * travel_m;
  const double rotation_sigma =
      options.drift_rotation_base_rad + options.drift_rotation_per_m_rad * travel_m;
  return std::hypot(innovation.x, innovation.y) <= options.gate_sigmas * translation_sigma &&
         std::abs(NormalizeAngle(innovation.theta)) <= options.gate_sigmas * rotation_sigma;
}

bool IsImmediate(const Rigid2& innovation, const LoopClosureVerificationOptions& options) {
  return std::hypot(innovation.x, innovation.y) <= options.immediate_translation_m &&
         std::abs(NormalizeAngle(innovation.theta)) <= options.immediate_rotation_rad;
}

void TravelGraph::AddSubmap(int id, double first_travel_m) {
  SEEKMAP_CHECK(id == num_submaps(), "TravelGraph: submap %d added out of order", id);
  first_travel_m_.push_back(first_travel_m);
  joined_.emplace_back();
}

void TravelGraph::Join(int a, int b) {
  SEEKMAP_CHECK(a >= 0 && b >= 0 && a < num_submaps() && b < num_submaps(),
                "TravelGraph: unknown submap");
  if (a == b) return;
  if (std::find(joined_[a].begin(), joined_[a].end(), b) != joined_[a].end()) return;
  joined_[a].push_back(b);
  joined_[b].push_back(a);
}

double TravelGraph::Distance(double travel_m, const std::vector<int>& node_submaps,
                             int target) const {
  SEEKMAP_CHECK(target >= 0 && target < num_submaps(), "TravelGraph: unknown submap %d", target);
  const int n = num_submaps();
  std::vector<double> distance(n, std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (int s : node_submaps) {
    SEEKMAP_CHECK(s >= 0 && s < n, "TravelGraph: unknown submap %d", s);
    const double d = std::abs(travel_m - first_travel_m_[s]);
    if (d < distance[s]) {
      distance[s] = d;
      queue.push({d, s});
    }
  }
  while (!queue.empty()) {
    const auto [d, s] = queue.top();
    queue.pop();
    if (d > distance[s]) continue;
    if (s == target) return d;
    auto relax = [&](int t, double length) {
      if (d + length < distance[t]) {
        distance[t] = d + length;
        queue.push({distance[t], t});
      }
    };
    if (s > 0) relax(s - 1, std::abs(first_travel_m_[s] - first_travel_m_[s - 1]));
    if (s + 1 < n) relax(s + 1, std::abs(first_travel_m_[s + 1] - first_travel_m_[s]));
    for (int t : joined_[s]) relax(t, 0.0);
  }
  return distance[target];
}

}  // namespace seekmap::mapping
