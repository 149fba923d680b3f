#include "drivers/sim/explorer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <functional>
#include <iostream>
#include <limits>
#include <numbers>
#include <queue>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"
#include "drivers/sim/sim_robot.h"

namespace seekmap::drivers::sim {
namespace {

constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
constexpr double kStepLength[8] = {
    1, 1, 1, 1, std::numbers::sqrt2, std::numbers::sqrt2, std::numbers::sqrt2, std::numbers::sqrt2};
// Paths pay extra for cells with less clearance than this, metres, up to
// kClearanceWeight times the step length.
constexpr double kPreferredClearanceM = 0.6;
constexpr double kClearanceWeight = 3.0;
// The greedy set cover stops when the best candidate adds less than this
// area, m^2.
constexpr double kMinViewpointGainM2 = 0.05;
// Heading error beyond which the robot turns in place before driving, rad.
constexpr double kTurnInPlaceRad = 0.6;
// A collision replans; the third on the way to one goal drops it.
constexpr int kMaxGoalFailures = 3;
// After a collision the robot reverses at this speed for this long, m/s, s.
constexpr double kRecoverSpeedMps = 0.15;
constexpr double kRecoverS = 1.0;
// Near obstacles the speed drops linearly from cruise (at this much clearance
// beyond the robot's radius, metres) to kMinSpeedFraction of it (at none).
constexpr double kSlowClearanceM = 0.3;
constexpr double kMinSpeedFraction = 0.3;
// The spin at a viewpoint also ends when this fraction of its cells is seen.
constexpr double kSpinDoneFraction = 0.99;

absl::Status CheckRange(double value, double lo, double hi, bool lo_open, const char* field) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (!ok) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " must be in ", lo_open ? "(" : "[", lo, ", ", hi, "], got ", value));
  }
  return absl::OkStatus();
}

// 8-connected flood fill from `seeds` over cells where pass(cx, cy) holds;
// sets mark[index] = 1 and returns the count.
template <typename Pass>
int Flood(const World& world, const std::vector<int>& seeds, Pass&& pass,
          std::vector<uint8_t>* mark, std::vector<int>* filled = nullptr) {
  const int w = world.width_cells();
  std::deque<int> queue;
  int count = 0;
  for (int s : seeds) {
    if ((*mark)[s] == 0) {
      (*mark)[s] = 1;
      ++count;
      queue.push_back(s);
    }
  }
  while (!queue.empty()) {
    const int c = queue.front();
    queue.pop_front();
    if (filled != nullptr) filled->push_back(c);
    const int cx = c % w;
    const int cy = c / w;
    for (int k = 0; k < 8; ++k) {
      const int nx = cx + kDx[k];
      const int ny = cy + kDy[k];
      if (!world.InBounds(nx, ny)) continue;
      const int n = world.Index(nx, ny);
      if ((*mark)[n] != 0 || !pass(nx, ny)) continue;
      (*mark)[n] = 1;
      ++count;
      queue.push_back(n);
    }
  }
  return count;
}

}  // namespace

absl::Status ExplorerOptions::Validate() const {
  struct Check {
    double value, lo, hi;
    bool lo_open;
    const char* field;
  };
  const Check checks[] = {
      {robot_radius_m, 0.0, 5.0, true, "explorer.robot_radius_m"},
      {safety_margin_m, 0.0, 1.0, false, "explorer.safety_margin_m"},
      {view_range_m, 0.0, 80.0, true, "explorer.view_range_m"},
      {viewpoint_spacing_m, 0.0, 10.0, true, "explorer.viewpoint_spacing_m"},
      {cruise_speed_mps, 0.0, 10.0, true, "explorer.cruise_speed_mps"},
      {max_angular_speed_radps, 0.0, 10.0, true, "explorer.max_angular_speed_radps"},
      {lookahead_m, 0.0, 5.0, true, "explorer.lookahead_m"},
      {goal_tolerance_m, 0.0, 5.0, true, "explorer.goal_tolerance_m"},
      {goal_timeout_slack_s, 0.0, 3600.0, false, "explorer.goal_timeout_slack_s"},
      {spin_rad, 0.0, 4.0 * std::numbers::pi, false, "explorer.spin_rad"},
      {viewpoint_done_fraction, 0.0, 1.0, true, "explorer.viewpoint_done_fraction"},
  };
  for (const Check& c : checks) {
    if (auto s = CheckRange(c.value, c.lo, c.hi, c.lo_open, c.field); !s.ok()) return s;
  }
  return absl::OkStatus();
}

Explorer::Explorer(const World* world, const ExplorerOptions& options, const sensors::Pose2& start)
    : world_(world), options_(options) {
  SEEKMAP_CHECK(world_ != nullptr, "Explorer: null world");
  SEEKMAP_CHECK_OK(options_.Validate());
  const size_t cells = static_cast<size_t>(world_->width_cells()) * world_->height_cells();
  reachable_.assign(cells, 0);
  target_.assign(cells, 0);
  seen_.assign(cells, 0);
  owner_.assign(cells, -1);
  last_theta_ = start.theta;
  const int cx = world_->CellX(start.x);
  const int cy = world_->CellY(start.y);
  const int start_cell = NearestReachableCell(cx, cy);
  if (start_cell < 0) {
    finished_ = true;
    mode_ = Mode::kDone;
    return;
  }
  Plan(start_cell);
}

int Explorer::NearestReachableCell(int cx, int cy) const {
  // Before Plan, "reachable" means traversable; after, membership of R.
  const bool planned = reachable_count_ > 0;
  const double threshold = options_.robot_radius_m + options_.safety_margin_m;
  auto ok = [&](int x, int y) {
    if (!world_->InBounds(x, y)) return false;
    return planned ? reachable_[world_->Index(x, y)] != 0 : world_->ClearanceM(x, y) >= threshold;
  };
  if (ok(cx, cy)) return world_->Index(cx, cy);
  const int max_radius = static_cast<int>(std::ceil(2.0 / world_->resolution_m()));
  for (int r = 1; r <= max_radius; ++r) {
    int best = -1;
    int best_d2 = std::numeric_limits<int>::max();
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        if (std::max(std::abs(dx), std::abs(dy)) != r) continue;
        const int d2 = dx * dx + dy * dy;
        if (d2 < best_d2 && ok(cx + dx, cy + dy)) {
          best_d2 = d2;
          best = world_->Index(cx + dx, cy + dy);
        }
      }
    }
    if (best >= 0) return best;
  }
  return -1;
}

void Explorer::Plan(int start_cell) {
  const World& world = *world_;
  const int w = world.width_cells();
  const int h = world.height_cells();
  const double res = world.resolution_m();
  const double threshold = options_.robot_radius_m + options_.safety_margin_m;

  reachable_count_ = Flood(
      world, {start_cell}, [&](int x, int y) { return world.ClearanceM(x, y) >= threshold; },
      &reachable_);
  std::vector<int> reachable_cells;
  reachable_cells.reserve(reachable_count_);
  for (int i = 0; i < w * h; ++i) {
    if (reachable_[i]) reachable_cells.push_back(i);
  }
  {
    std::vector<uint8_t> connected(reachable_.size(), 0);
    connected_free_count_ = Flood(
        world, reachable_cells, [&](int x, int y) { return !world.IsOccupied(x, y); }, &connected);
  }

  // Candidates: per block, the reachable cell with the largest clearance.
  const int block = std::max(1, static_cast<int>(std::lround(options_.viewpoint_spacing_m / res)));
  const int blocks_x = (w + block - 1) / block;
  const int blocks_y = (h + block - 1) / block;
  std::vector<int> best(static_cast<size_t>(blocks_x) * blocks_y, -1);
  for (int c : reachable_cells) {
    const int b = (c / w / block) * blocks_x + (c % w) / block;
    if (best[b] < 0 ||
        world.ClearanceM(c % w, c / w) > world.ClearanceM(best[b] % w, best[b] / w)) {
      best[b] = c;
    }
  }
  std::vector<int> candidates;
  for (int c : best) {
    if (c >= 0) candidates.push_back(c);
  }

  // Visible sets.
  const int rays = std::max(
      8, static_cast<int>(std::ceil(2.0 * std::numbers::pi * options_.view_range_m / res)));
  std::vector<std::vector<int>> visible(candidates.size());
  std::vector<int> stamp(reachable_.size(), -1);
  for (size_t i = 0; i < candidates.size(); ++i) {
    const int c = candidates[i];
    const double x = world.CellCentreX(c % w);
    const double y = world.CellCentreY(c / w);
    std::vector<int>& cells = visible[i];
    const int id = static_cast<int>(i);
    for (int r = 0; r < rays; ++r) {
      const double angle = 2.0 * std::numbers::pi * r / rays;
      world.TraceRay(x, y, angle, options_.view_range_m, [&](int vx, int vy) {
        const int v = world.Index(vx, vy);
        if (stamp[v] != id) {
          stamp[v] = id;
          cells.push_back(v);
        }
      });
    }
    for (int v : cells) {
      if (!target_[v]) {
        target_[v] = 1;
        ++target_count_;
      }
    }
  }

  // Lazy greedy set cover (gains only shrink as cells get covered).
  const int min_gain = std::max(1, static_cast<int>(kMinViewpointGainM2 / (res * res)));
  std::vector<uint8_t> covered(reachable_.size(), 0);
  std::priority_queue<std::pair<int, int>> heap;  // (gain, -index) for determinism
  for (size_t i = 0; i < visible.size(); ++i) {
    heap.push({static_cast<int>(visible[i].size()), -static_cast<int>(i)});
  }
  while (!heap.empty()) {
    auto [stale_gain, neg_index] = heap.top();
    heap.pop();
    const int i = -neg_index;
    int gain = 0;
    for (int v : visible[i]) gain += covered[v] ? 0 : 1;
    if (gain < min_gain) continue;
    if (!heap.empty() && gain < heap.top().first) {
      heap.push({gain, neg_index});
      continue;
    }
    Viewpoint vp;
    vp.cell = candidates[i];
    for (int v : visible[i]) {
      if (!covered[v]) {
        covered[v] = 1;
        vp.cells.push_back(v);
        owner_[v] = static_cast<int>(viewpoints_.size());
      }
    }
    viewpoints_.push_back(std::move(vp));
  }
  viewpoint_at_.assign(reachable_.size(), -1);
  for (size_t i = 0; i < viewpoints_.size(); ++i) {
    viewpoint_at_[viewpoints_[i].cell] = static_cast<int>(i);
  }
}

void Explorer::Observe(const sensors::Pose2& laser_pose, const sensors::LaserScan& scan) {
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double angle = laser_pose.theta + scan.angle_min_rad + i * scan.angle_increment_rad;
    const double range =
        std::min({static_cast<double>(scan.ranges_m[i]), scan.max_range_m, options_.view_range_m});
    world_->TraceRay(laser_pose.x, laser_pose.y, angle, range, [&](int cx, int cy) {
      const int c = world_->Index(cx, cy);
      if (seen_[c]) return;
      seen_[c] = 1;
      if (target_[c]) {
        ++seen_target_count_;
        if (owner_[c] >= 0) ++viewpoints_[owner_[c]].seen;
      }
    });
  }
}

double Explorer::coverage() const {
  return target_count_ == 0 ? 1.0 : static_cast<double>(seen_target_count_) / target_count_;
}

bool Explorer::ViewpointSatisfied(const Viewpoint& v) const {
  return v.cells.empty() ||
         v.seen >= options_.viewpoint_done_fraction * static_cast<double>(v.cells.size());
}

bool Explorer::SelectGoal(const sensors::Pose2& pose, double time_s) {
  bool any = false;
  for (Viewpoint& v : viewpoints_) {
    if (v.done) continue;
    if (ViewpointSatisfied(v)) {
      v.done = true;
      ++skipped_count_;
    } else {
      any = true;
    }
  }
  if (!any) return false;
  const World& world = *world_;
  const int w = world.width_cells();
  const int start = NearestReachableCell(world.CellX(pose.x), world.CellY(pose.y));
  if (start < 0) return false;

  // Dijkstra from the robot's cell; the first remaining viewpoint settled is
  // the nearest one.
  std::vector<float> cost(reachable_.size(), std::numeric_limits<float>::infinity());
  std::vector<int> parent(reachable_.size(), -1);
  using Entry = std::pair<float, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  cost[start] = 0.0f;
  open.push({0.0f, start});
  int found = -1;
  while (!open.empty()) {
    const auto [c_cost, c] = open.top();
    open.pop();
    if (c_cost > cost[c]) continue;
    const int vp = viewpoint_at_[c];
    if (vp >= 0 && !viewpoints_[vp].done) {
      found = c;
      break;
    }
    const int cx = c % w;
    const int cy = c / w;
    for (int k = 0; k < 8; ++k) {
      const int nx = cx + kDx[k];
      const int ny = cy + kDy[k];
      if (!world.InBounds(nx, ny)) continue;
      const int n = world.Index(nx, ny);
      if (!reachable_[n]) continue;
      const double clearance = world.ClearanceM(nx, ny);
      const double penalty =
          kClearanceWeight * std::max(0.0, kPreferredClearanceM - clearance) / kPreferredClearanceM;
      const float n_cost = c_cost + static_cast<float>(kStepLength[k] * (1.0 + penalty));
      if (n_cost < cost[n]) {
        cost[n] = n_cost;
        parent[n] = c;
        open.push({n_cost, n});
      }
    }
  }
  if (found < 0) {
    // The rest is unreachable from here (R is connected, so only when the
    // robot was pushed off it far away): drop everything.
    for (Viewpoint& v : viewpoints_) {
      if (!v.done) {
        v.done = true;
        ++dropped_count_;
      }
    }
    return false;
  }
  goal_ = viewpoint_at_[found];
  path_.clear();
  for (int c = found; c >= 0; c = parent[c]) {
    path_.push_back({world.CellCentreX(c % w), world.CellCentreY(c / w)});
  }
  std::reverse(path_.begin(), path_.end());
  path_index_ = 0;
  const double length_m = cost[found] * world.resolution_m();
  goal_deadline_s_ =
      time_s + 2.0 * length_m / options_.cruise_speed_mps + options_.goal_timeout_slack_s;
  return true;
}

Explorer::Command Explorer::Follow(const sensors::Pose2& pose) {
  // Closest path point, searched a little ahead of the last one.
  const size_t window_end = std::min(path_.size(), path_index_ + 40);
  double best_d2 = std::numeric_limits<double>::infinity();
  size_t best = path_index_;
  for (size_t i = path_index_; i < window_end; ++i) {
    const double d2 = std::pow(path_[i].x - pose.x, 2) + std::pow(path_[i].y - pose.y, 2);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  path_index_ = best;
  size_t target = path_.size() - 1;
  for (size_t i = path_index_; i < path_.size(); ++i) {
    if (std::hypot(path_[i].x - pose.x, path_[i].y - pose.y) >= options_.lookahead_m) {
      target = i;
      break;
    }
  }
  const double dx = path_[target].x - pose.x;
  const double dy = path_[target].y - pose.y;
  const double distance = std::hypot(dx, dy);
  const double alpha = WrapAngle(std::atan2(dy, dx) - pose.theta);
  const double max_omega = options_.max_angular_speed_radps;
  if (std::abs(alpha) > kTurnInPlaceRad) {
    return {0.0, std::clamp(2.0 * alpha, -max_omega, max_omega)};
  }
  const Point& goal = path_.back();
  const double to_goal = std::hypot(goal.x - pose.x, goal.y - pose.y);
  // Slow down for the goal (0.4 m/s^2 braking) and in sharp turns.
  double v = std::min(options_.cruise_speed_mps, std::sqrt(2.0 * 0.4 * to_goal) + 0.05);
  v *= std::cos(alpha);
  const double margin = world_->ClearanceAtM(pose.x, pose.y) - options_.robot_radius_m;
  v *= kMinSpeedFraction +
       (1.0 - kMinSpeedFraction) * std::clamp(margin / kSlowClearanceM, 0.0, 1.0);
  // Pure pursuit (Coulter, CMU-RI-TR-92-01): curvature 2 sin(alpha) / L.
  const double curvature = 2.0 * std::sin(alpha) / std::max(distance, 1e-3);
  double omega = v * curvature;
  if (std::abs(omega) > max_omega) {
    v *= max_omega / std::abs(omega);
    omega = std::clamp(omega, -max_omega, max_omega);
  }
  return {v, omega};
}

Explorer::Command Explorer::Update(const sensors::Pose2& pose, double time_s, bool collided) {
  for (int iteration = 0; iteration < 8 && !finished_; ++iteration) {
    switch (mode_) {
      case Mode::kSelect:
        if (!SelectGoal(pose, time_s)) {
          finished_ = true;
          mode_ = Mode::kDone;
          return {};
        }
        mode_ = Mode::kDrive;
        collided = false;
        break;
      case Mode::kDrive: {
        Viewpoint& v = viewpoints_[goal_];
        if (ViewpointSatisfied(v)) {
          v.done = true;
          ++skipped_count_;
          mode_ = Mode::kSelect;
          break;
        }
        if (time_s > goal_deadline_s_) {
          v.done = true;
          ++dropped_count_;
          mode_ = Mode::kSelect;
          break;
        }
        if (collided) {
          // Back off, then replan (from wherever the robot ends up).
          collided = false;
          if (++v.failures >= kMaxGoalFailures) {
            v.done = true;
            ++dropped_count_;
          }
          mode_ = Mode::kRecover;
          recover_until_s_ = time_s + kRecoverS;
          break;
        }
        const Point& goal = path_.back();
        if (std::hypot(goal.x - pose.x, goal.y - pose.y) <= options_.goal_tolerance_m) {
          mode_ = Mode::kSpin;
          spun_rad_ = 0.0;
          last_theta_ = pose.theta;
          break;
        }
        return Follow(pose);
      }
      case Mode::kSpin: {
        Viewpoint& v = viewpoints_[goal_];
        spun_rad_ += std::abs(WrapAngle(pose.theta - last_theta_));
        last_theta_ = pose.theta;
        if (spun_rad_ >= options_.spin_rad ||
            v.seen >= kSpinDoneFraction * static_cast<double>(v.cells.size())) {
          v.done = true;
          ++visited_count_;
          mode_ = Mode::kSelect;
          break;
        }
        return {0.0, options_.max_angular_speed_radps};
      }
      case Mode::kRecover:
        if (time_s >= recover_until_s_) {
          mode_ = Mode::kSelect;
          break;
        }
        return {-kRecoverSpeedMps, 0.0};
      case Mode::kDone:
        finished_ = true;
        break;
    }
  }
  return {};
}

std::optional<sensors::Pose2> Explorer::DefaultStartPose(const World& world, double clearance_m) {
  const int w = world.width_cells();
  const int h = world.height_cells();
  std::vector<uint8_t> mark(static_cast<size_t>(w) * h, 0);
  auto pass = [&](int x, int y) { return world.ClearanceM(x, y) >= clearance_m; };
  int best_size = 0;
  int best_cell = -1;
  const double centre_x = 0.5 * w;
  const double centre_y = 0.5 * h;
  for (int i = 0; i < w * h; ++i) {
    if (mark[i] || !pass(i % w, i / w)) continue;
    std::vector<int> component;
    const int size = Flood(world, {i}, pass, &mark, &component);
    double best_d2 = std::numeric_limits<double>::infinity();
    int closest = -1;
    for (int c : component) {
      const double d2 = std::pow(c % w + 0.5 - centre_x, 2) + std::pow(c / w + 0.5 - centre_y, 2);
      if (d2 < best_d2 || (d2 == best_d2 && c < closest)) {
        best_d2 = d2;
        closest = c;
      }
    }
    if (size > best_size) {
      best_size = size;
      best_cell = closest;
    }
  }
  if (best_cell < 0) return std::nullopt;
  return sensors::Pose2{world.CellCentreX(best_cell % w), world.CellCentreY(best_cell / w), 0.0};
}

bool Explorer::PathExists(const World& world, double clearance_m, double ax_m, double ay_m,
                          double bx_m, double by_m) {
  const int ax = world.CellX(ax_m);
  const int ay = world.CellY(ay_m);
  const int bx = world.CellX(bx_m);
  const int by = world.CellY(by_m);
  if (world.ClearanceM(ax, ay) < clearance_m || world.ClearanceM(bx, by) < clearance_m) {
    return false;
  }
  std::vector<uint8_t> mark(static_cast<size_t>(world.width_cells()) * world.height_cells(), 0);
  Flood(
      world, {world.Index(ax, ay)},
      [&](int x, int y) { return world.ClearanceM(x, y) >= clearance_m; }, &mark);
  return mark[world.Index(bx, by)] != 0;
}

}  // namespace seekmap::drivers::sim
