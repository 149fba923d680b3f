// Template implementations for world.h; include world.h, not this file.
#ifndef SEEKMAP_DRIVERS_SIM_WORLD_INL_H_
#define SEEKMAP_DRIVERS_SIM_WORLD_INL_H_

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace seekmap::drivers::sim {
namespace internal {

template <typename Visit>
double Traverse(const World& world, double x_m, double y_m, double angle_rad, double range_m,
                Visit&& visit) {
  const double res = world.resolution_m();
  int cx = world.CellX(x_m);
  int cy = world.CellY(y_m);
  if (world.IsOccupied(cx, cy)) return 0.0;
  visit(cx, cy);
  const double dx = std::cos(angle_rad);
  const double dy = std::sin(angle_rad);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int step_x = dx > 0.0 ? 1 : (dx < 0.0 ? -1 : 0);
  const int step_y = dy > 0.0 ? 1 : (dy < 0.0 ? -1 : 0);
  // Distance along the ray to the next vertical / horizontal cell boundary,
  // and between successive ones.
  const double t_delta_x = step_x != 0 ? res / std::abs(dx) : kInf;
  const double t_delta_y = step_y != 0 ? res / std::abs(dy) : kInf;
  double t_max_x = kInf;
  double t_max_y = kInf;
  if (step_x > 0) t_max_x = ((cx + 1) * res - x_m) / dx;
  if (step_x < 0) t_max_x = (cx * res - x_m) / dx;
  if (step_y > 0) t_max_y = ((cy + 1) * res - y_m) / dy;
  if (step_y < 0) t_max_y = (cy * res - y_m) / dy;
  while (true) {
    double t;
    if (t_max_x < t_max_y) {
      t = t_max_x;
      cx += step_x;
      t_max_x += t_delta_x;
    } else {
      t = t_max_y;
      cy += step_y;
      t_max_y += t_delta_y;
    }
    if (t >= range_m) return range_m;
    if (world.IsOccupied(cx, cy)) return std::max(t, 0.0);
    visit(cx, cy);
  }
}

}  // namespace internal

template <typename Visit>
void World::TraceRay(double x_m, double y_m, double angle_rad, double range_m,
                     Visit&& visit) const {
  internal::Traverse(*this, x_m, y_m, angle_rad, range_m, std::forward<Visit>(visit));
}

}  // namespace seekmap::drivers::sim

#endif  // SEEKMAP_DRIVERS_SIM_WORLD_INL_H_
