#include "core/slam/line_extractor.h"

#include <cmath>
#include <cstdlib>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"

namespace seekmap::slam {
namespace {

struct Fit {
  Eigen::Vector2d centroid;
  Eigen::Vector2d direction;  // unit
  double rms = 0.0;
};

// Total least squares line through points [first, last].
Fit FitLine(const std::vector<Eigen::Vector2d>& p, int first, int last) {
  const int n = last - first + 1;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i = first; i <= last; ++i) c += p[i];
  c /= n;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (int i = first; i <= last; ++i) {
    const Eigen::Vector2d d = p[i] - c;
    sxx += d.x() * d.x();
    sxy += d.x() * d.y();
    syy += d.y() * d.y();
  }
  // Principal axis of the 2x2 scatter matrix.
  const double angle = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  Fit fit;
  fit.centroid = c;
  fit.direction = Eigen::Vector2d(std::cos(angle), std::sin(angle));
  const Eigen::Vector2d normal(-fit.direction.y(), fit.direction.x());
  double sum = 0.0;
  for (int i = first; i <= last; ++i) {
    const double d = normal.dot(p[i] - c);
    sum += d * d;
  }
  fit.rms = std::sqrt(sum / n);
  return fit;
}

double MaxDistance(const std::vector<Eigen::Vector2d>& p, int first, int last, const Fit& fit) {
  const Eigen::Vector2d normal(-fit.direction.y(), fit.direction.x());
  double worst = 0.0;
  for (int i = first; i <= last; ++i)
    worst = std::max(worst, std::abs(normal.dot(p[i] - fit.centroid)));
  return worst;
}

// Recursive split of [first, last] at the point farthest from the chord.
void Split(const std::vector<Eigen::Vector2d>& p, int first, int last,
           const LineExtractorOptions& options, std::vector<std::pair<int, int>>* out) {
  if (last - first + 1 < 2) return;
  const Eigen::Vector2d a = p[first], b = p[last];
  const Eigen::Vector2d chord = b - a;
  const double length = chord.norm();
  int worst = -1;
  double worst_distance = 0.0;
  for (int i = first + 1; i < last; ++i) {
    const double d =
        length > 1e-9
            ? std::abs(chord.x() * (p[i].y() - a.y()) - chord.y() * (p[i].x() - a.x())) / length
            : (p[i] - a).norm();
    if (d > worst_distance) {
      worst_distance = d;
      worst = i;
    }
  }
  if (worst >= 0 && worst_distance > options.split_distance_m) {
    Split(p, first, worst, options, out);
    Split(p, worst, last, options, out);
    return;
  }
  out->emplace_back(first, last);
}

LineSegment MakeSegment(const std::vector<Eigen::Vector2d>& p, const std::vector<int>& beams,
                        int first, int last, const Fit& fit) {
  LineSegment s;
  s.start = fit.centroid + fit.direction * fit.direction.dot(p[first] - fit.centroid);
  s.end = fit.centroid + fit.direction * fit.direction.dot(p[last] - fit.centroid);
  s.rms_residual_m = fit.rms;
  s.num_points = last - first + 1;
  s.first_beam = beams.empty() ? first : beams[first];
  s.last_beam = beams.empty() ? last : beams[last];
  return s;
}

}  // namespace

bool LineExtractorOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(min_range_m >= 0.0) || !(max_range_m > min_range_m)) {
    return fail("min_range_m/max_range_m: need 0 <= min < max");
  }
  if (!(no_return_margin_m >= 0.0)) return fail("no_return_margin_m: must be >= 0");
  if (!(max_point_gap_m > 0.0)) return fail("max_point_gap_m: must be > 0");
  if (!(split_distance_m > 0.0)) return fail("split_distance_m: must be > 0");
  if (min_num_points < 2)
    return fail(absl::StrCat("min_num_points: must be >= 2, got ", min_num_points));
  if (!(min_length_m >= 0.0)) return fail("min_length_m: must be >= 0");
  if (!(merge_angle_rad >= 0.0 && merge_angle_rad < M_PI / 2)) {
    return fail("merge_angle_rad: must be in [0, pi/2)");
  }
  return true;
}

LineSegment LineSegment::Transformed(const Rigid2& transform) const {
  LineSegment s = *this;
  s.start = transform * start;
  s.end = transform * end;
  return s;
}

std::vector<LineSegment> ExtractLines(const std::vector<Eigen::Vector2d>& points,
                                      const std::vector<int>& beams,
                                      const LineExtractorOptions& options) {
  std::string error;
  SEEKMAP_CHECK(options.IsValid(&error), "%s", error.c_str());
  SEEKMAP_CHECK(beams.empty() || beams.size() == points.size());
  std::vector<LineSegment> lines;
  const int n = static_cast<int>(points.size());
  int cluster_start = 0;
  for (int i = 1; i <= n; ++i) {
    if (i < n && (points[i] - points[i - 1]).norm() <= options.max_point_gap_m) continue;
    // Cluster [cluster_start, i - 1]: split, fit, then merge neighbours.
    std::vector<std::pair<int, int>> pieces;
    Split(points, cluster_start, i - 1, options, &pieces);
    std::vector<std::pair<int, int>> merged;
    for (const auto& piece : pieces) {
      if (!merged.empty()) {
        const auto& prev = merged.back();
        const Fit a = FitLine(points, prev.first, prev.second);
        const Fit b = FitLine(points, piece.first, piece.second);
        const double angle = std::acos(std::min(1.0, std::abs(a.direction.dot(b.direction))));
        if (angle < options.merge_angle_rad) {
          const Fit both = FitLine(points, prev.first, piece.second);
          if (MaxDistance(points, prev.first, piece.second, both) <= options.split_distance_m) {
            merged.back().second = piece.second;
            continue;
          }
        }
      }
      merged.push_back(piece);
    }
    for (const auto& [first, last] : merged) {
      if (last - first + 1 < options.min_num_points) continue;
      const LineSegment s = MakeSegment(points, beams, first, last, FitLine(points, first, last));
      if (s.length() >= options.min_length_m) lines.push_back(s);
    }
    cluster_start = i;
  }
  return lines;
}

std::vector<LineSegment> ExtractLines(const sensors::LaserScan& scan,
                                      const LineExtractorOptions& options) {
  std::vector<Eigen::Vector2d> points;
  std::vector<int> beams;
  const double no_return =
      scan.max_range_m > 0.0 ? scan.max_range_m - options.no_return_margin_m : INFINITY;
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r = scan.ranges_m[i];
    if (!std::isfinite(r) || r < options.min_range_m || r > options.max_range_m || r >= no_return) {
      continue;
    }
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    points.emplace_back(r * std::cos(a), r * std::sin(a));
    beams.push_back(static_cast<int>(i));
  }
  return ExtractLines(points, beams, options);
}

}  // namespace seekmap::slam
