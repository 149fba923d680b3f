#include "core/navgraph/door_detector.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"

namespace seekmap::navgraph {

absl::Status DoorDetectorOptions::Validate() const {
  auto bad = [](const char* field, const char* what) {
    return absl::InvalidArgumentError(absl::StrCat("door.", field, " ", what));
  };
  if (!(min_door_width_m > 0.0)) return bad("min_door_width_m", "must be > 0");
  if (!(max_door_width_m > min_door_width_m)) {
    return bad("max_door_width_m", "must be > min_door_width_m");
  }
  if (!(jamb_window_m > 0.0)) return bad("jamb_window_m", "must be > 0");
  if (!(max_passage_length_m > 0.0)) return bad("max_passage_length_m", "must be > 0");
  if (!(min_crossing_m >= 0.0)) return bad("min_crossing_m", "must be >= 0");
  if (!(min_step_m >= 0.0)) return bad("min_step_m", "must be >= 0");
  return absl::OkStatus();
}

std::optional<Opening> MeasureOpening(const sensors::LaserScan& scan,
                                      const DoorDetectorOptions& options) {
  std::vector<Eigen::Vector2d> left, right;
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r = scan.ranges_m[i];
    if (!(r > 0.0) || r >= scan.max_range_m) continue;
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    const Eigen::Vector2d q(r * std::cos(a), r * std::sin(a));
    if (std::abs(q.x()) > options.jamb_window_m || q.norm() > options.max_door_width_m) continue;
    (q.y() > 0.0 ? left : right).push_back(q);
  }
  std::optional<Opening> best;
  for (const Eigen::Vector2d& l : left) {
    for (const Eigen::Vector2d& r : right) {
      const double width = (l - r).norm();
      if (best.has_value() && width >= best->width_m) continue;
      // The laser must be in the opening: it projects inside the segment and
      // lies close to it.
      const Eigen::Vector2d d = l - r;
      const double t = -r.dot(d) / d.squaredNorm();
      if (t <= 0.0 || t >= 1.0) continue;
      if ((r + t * d).norm() > options.jamb_window_m) continue;
      best = Opening{width, l, r};
    }
  }
  return best;
}

std::optional<DoorObservation> DoorDetector::AddScan(const Rigid2& laser_pose,
                                                     const sensors::LaserScan& scan) {
  const Eigen::Vector2d position = laser_pose.translation();
  double step = 0.0;
  if (have_last_) {
    step = (position - last_position_).norm();
    if (step < options_.min_step_m) return std::nullopt;
  }
  const Eigen::Vector2d previous = have_last_ ? last_position_ : position;
  have_last_ = true;
  last_position_ = position;

  const std::optional<Opening> opening = MeasureOpening(scan, options_);
  const bool narrow = opening.has_value() && opening->width_m >= options_.min_door_width_m &&
                      opening->width_m <= options_.max_door_width_m;
  if (narrow) {
    if (wait_for_wide_) return std::nullopt;
    if (!in_passage_) {
      in_passage_ = true;
      passage_length_m_ = step;
      passage_start_ = previous;
      best_width_m_ = std::numeric_limits<double>::infinity();
    } else {
      passage_length_m_ += step;
    }
    if (passage_length_m_ > options_.max_passage_length_m) {
      in_passage_ = false;
      wait_for_wide_ = true;
      return std::nullopt;
    }
    if (opening->width_m < best_width_m_) {
      best_width_m_ = opening->width_m;
      best_left_ = laser_pose * opening->left;
      best_right_ = laser_pose * opening->right;
    }
    return std::nullopt;
  }
  wait_for_wide_ = false;
  if (!in_passage_) return std::nullopt;
  in_passage_ = false;
  passage_length_m_ += step;
  if (passage_length_m_ > options_.max_passage_length_m) return std::nullopt;
  const Eigen::Vector2d centre = 0.5 * (best_left_ + best_right_);
  const Eigen::Vector2d along = best_left_ - best_right_;
  if (along.norm() < 1e-6) return std::nullopt;
  Eigen::Vector2d normal(-along.y(), along.x());
  normal.normalize();
  const double s0 = normal.dot(passage_start_ - centre);
  const double s1 = normal.dot(position - centre);
  if (s0 * s1 >= 0.0 || std::abs(s1 - s0) < options_.min_crossing_m) return std::nullopt;
  DoorObservation door;
  door.centre = centre;
  door.jambs = {best_left_.x(), best_left_.y(), best_right_.x(), best_right_.y()};
  door.direction = s1 > 0.0 ? normal : Eigen::Vector2d(-normal);
  return door;
}

}  // namespace seekmap::navgraph
