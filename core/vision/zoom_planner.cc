#include "core/vision/zoom_planner.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "absl/strings/str_format.h"

namespace seekmap::vision {
namespace {

constexpr double kEps = 1e-9;

bool Covers(double x0, double y0, double w, double h, const ZoomHypothesis& p) {
  return p.x >= x0 - kEps && p.x <= x0 + w + kEps && p.y >= y0 - kEps && p.y <= y0 + h + kEps;
}

}  // namespace

absl::StatusOr<std::vector<ZoomWindow>> PlanZoomWindows(
    const std::vector<ZoomHypothesis>& hypotheses, int image_width, int image_height, double zoom) {
  if (image_width <= 0 || image_height <= 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("image size must be positive, got %dx%d", image_width, image_height));
  }
  if (!std::isfinite(zoom) || zoom < 1.0) {
    return absl::InvalidArgumentError(absl::StrFormat("zoom must be >= 1, got %g", zoom));
  }
  if (hypotheses.size() > static_cast<size_t>(kMaxZoomHypotheses)) {
    return absl::InvalidArgumentError(absl::StrFormat("%d hypotheses, at most %d can be planned",
                                                      hypotheses.size(), kMaxZoomHypotheses));
  }
  for (size_t i = 0; i < hypotheses.size(); ++i) {
    const ZoomHypothesis& p = hypotheses[i];
    if (!(p.x >= 0.0 && p.x <= image_width && p.y >= 0.0 && p.y <= image_height)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("hypothesis %d at (%g, %g) is outside the %dx%d image", i, p.x, p.y,
                          image_width, image_height));
    }
  }
  const double w = image_width / zoom;
  const double h = image_height / zoom;
  const int n = static_cast<int>(hypotheses.size());
  // Candidate windows and what each covers (n^2 x n flags).
  struct Candidate {
    double x0, y0;
    std::vector<int> covered;
  };
  std::vector<Candidate> candidates;
  candidates.reserve(static_cast<size_t>(n) * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      Candidate c{std::clamp(hypotheses[i].x, 0.0, image_width - w),
                  std::clamp(hypotheses[j].y, 0.0, image_height - h),
                  {}};
      for (int k = 0; k < n; ++k) {
        if (Covers(c.x0, c.y0, w, h, hypotheses[k])) c.covered.push_back(k);
      }
      candidates.push_back(std::move(c));
    }
  }
  std::vector<uint8_t> remaining(n, 1);
  int left = n;
  std::vector<ZoomWindow> windows;
  while (left > 0) {
    int best = -1, best_count = 0;
    double best_score = 0.0;
    for (int c = 0; c < static_cast<int>(candidates.size()); ++c) {
      int count = 0;
      double score = 0.0;
      for (int k : candidates[c].covered) {
        if (remaining[k]) {
          ++count;
          score += hypotheses[k].score;
        }
      }
      if (count > best_count || (count == best_count && count > 0 && score > best_score)) {
        best = c;
        best_count = count;
        best_score = score;
      }
    }
    // Every remaining hypothesis is covered by the candidate anchored at it.
    if (best < 0) return absl::InternalError("zoom planner: no candidate covers a hypothesis");
    double min_x = image_width, max_x = 0.0, min_y = image_height, max_y = 0.0;
    for (int k : candidates[best].covered) {
      if (!remaining[k]) continue;
      min_x = std::min(min_x, hypotheses[k].x);
      max_x = std::max(max_x, hypotheses[k].x);
      min_y = std::min(min_y, hypotheses[k].y);
      max_y = std::max(max_y, hypotheses[k].y);
    }
    ZoomWindow window;
    window.width = w;
    window.height = h;
    window.x0 = std::clamp((min_x + max_x) / 2 - w / 2, 0.0, image_width - w);
    window.y0 = std::clamp((min_y + max_y) / 2 - h / 2, 0.0, image_height - h);
    // The re-centred window covers the chosen hypotheses and possibly more
    // remaining ones: take those too.
    for (int k = 0; k < n; ++k) {
      if (remaining[k] && Covers(window.x0, window.y0, w, h, hypotheses[k])) {
        remaining[k] = 0;
        --left;
        window.hypotheses.push_back(k);
        window.object_ids.push_back(hypotheses[k].object_id);
      }
    }
    std::sort(window.object_ids.begin(), window.object_ids.end());
    window.object_ids.erase(std::unique(window.object_ids.begin(), window.object_ids.end()),
                            window.object_ids.end());
    windows.push_back(std::move(window));
  }
  return windows;
}

std::string ZoomLevelName(ZoomLevel level) {
  switch (level) {
    case ZoomLevel::kFar:
      return "far";
    case ZoomLevel::kIntermediate:
      return "intermediate";
    case ZoomLevel::kClose:
      return "close";
  }
  return "unknown";
}

absl::Status ZoomLevelOptions::Validate() const {
  if (!(horizontal_fov_deg > 0.0 && horizontal_fov_deg < 180.0)) {
    return absl::InvalidArgumentError("zoom_levels.horizontal_fov_deg must be in (0, 180)");
  }
  if (!(max_zoom >= 1.0)) return absl::InvalidArgumentError("zoom_levels.max_zoom must be >= 1");
  if (!(typical_object_size_m > 0.0)) {
    return absl::InvalidArgumentError("zoom_levels.typical_object_size_m must be > 0");
  }
  if (!(far_fill > 0.0 && far_fill < intermediate_fill && intermediate_fill < close_fill &&
        close_fill <= 1.0)) {
    return absl::InvalidArgumentError(
        "zoom_levels: need 0 < far_fill < intermediate_fill < close_fill <= 1");
  }
  if (!(min_useful_zoom >= 1.0)) {
    return absl::InvalidArgumentError("zoom_levels.min_useful_zoom must be >= 1");
  }
  if (!(min_zoom_ratio_between_levels >= 1.0)) {
    return absl::InvalidArgumentError("zoom_levels.min_zoom_ratio_between_levels must be >= 1");
  }
  if (!(no_zoom_range_m >= 0.0)) {
    return absl::InvalidArgumentError("zoom_levels.no_zoom_range_m must be >= 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<ZoomLevelChoice>> SelectZoomLevels(double range_m,
                                                              const ZoomLevelOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (!std::isfinite(range_m) || range_m < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("range_m must be finite and >= 0, got %g", range_m));
  }
  const std::vector<ZoomLevelChoice> look_as_is = {{ZoomLevel::kClose, 1.0}};
  if (range_m <= options.no_zoom_range_m) return look_as_is;
  const double view_at_zoom1_m =
      2.0 * range_m * std::tan(options.horizontal_fov_deg * std::numbers::pi / 360.0);
  std::vector<ZoomLevelChoice> levels;
  for (const auto& [level, fill] : {std::pair{ZoomLevel::kFar, options.far_fill},
                                    std::pair{ZoomLevel::kIntermediate, options.intermediate_fill},
                                    std::pair{ZoomLevel::kClose, options.close_fill}}) {
    const double zoom =
        std::clamp(fill * view_at_zoom1_m / options.typical_object_size_m, 1.0, options.max_zoom);
    if (zoom < options.min_useful_zoom) continue;
    if (!levels.empty() && zoom < levels.back().zoom * options.min_zoom_ratio_between_levels) {
      continue;
    }
    levels.push_back({level, zoom});
  }
  if (levels.empty()) return look_as_is;
  return levels;
}

absl::StatusOr<std::vector<ZoomStep>> PlanZoomSteps(const std::vector<ZoomHypothesis>& hypotheses,
                                                    int image_width, int image_height,
                                                    const ZoomStepOptions& options) {
  if (!(options.merge_zoom_ratio >= 1.0)) {
    return absl::InvalidArgumentError("zoom_steps.merge_zoom_ratio must be >= 1");
  }
  // Per level: (zoom, hypothesis index).
  std::vector<std::vector<std::pair<double, int>>> wanted(3);
  for (size_t i = 0; i < hypotheses.size(); ++i) {
    absl::StatusOr<std::vector<ZoomLevelChoice>> levels =
        SelectZoomLevels(hypotheses[i].range_m, options.levels);
    if (!levels.ok()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("hypothesis %d: %s", i, std::string(levels.status().message())));
    }
    for (const ZoomLevelChoice& choice : *levels) {
      wanted[static_cast<int>(choice.level)].push_back({choice.zoom, static_cast<int>(i)});
    }
  }
  std::vector<ZoomStep> steps;
  for (int level = 0; level < 3; ++level) {
    std::vector<std::pair<double, int>>& list = wanted[level];
    std::sort(list.begin(), list.end());
    for (size_t begin = 0; begin < list.size();) {
      const double zoom = list[begin].first;
      size_t end = begin;
      std::vector<ZoomHypothesis> group;
      std::vector<int> original;
      while (end < list.size() && list[end].first <= zoom * options.merge_zoom_ratio) {
        group.push_back(hypotheses[list[end].second]);
        original.push_back(list[end].second);
        ++end;
      }
      absl::StatusOr<std::vector<ZoomWindow>> windows =
          PlanZoomWindows(group, image_width, image_height, zoom);
      if (!windows.ok()) return windows.status();
      for (ZoomWindow& window : *windows) {
        for (int& k : window.hypotheses) k = original[k];
        std::sort(window.hypotheses.begin(), window.hypotheses.end());
        steps.push_back({static_cast<ZoomLevel>(level), zoom, std::move(window)});
      }
      begin = end;
    }
  }
  return steps;
}

}  // namespace seekmap::vision
