#include "core/vision/zoom_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>

namespace seekmap::vision {
namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;

// Exact minimum number of (width/z x height/z) windows covering all points:
// a set is coverable by one window iff its x extent <= w and y extent <= h
// (windows may be anywhere with the points inside the image). DP over subsets.
int BruteForceMinCover(const std::vector<ZoomHypothesis>& p, double zoom) {
  const int n = static_cast<int>(p.size());
  const double w = kWidth / zoom, h = kHeight / zoom;
  const int full = (1 << n) - 1;
  std::vector<uint8_t> coverable(full + 1, 0);
  for (int mask = 1; mask <= full; ++mask) {
    double min_x = 1e18, max_x = -1e18, min_y = 1e18, max_y = -1e18;
    for (int i = 0; i < n; ++i) {
      if (!(mask >> i & 1)) continue;
      min_x = std::min(min_x, p[i].x);
      max_x = std::max(max_x, p[i].x);
      min_y = std::min(min_y, p[i].y);
      max_y = std::max(max_y, p[i].y);
    }
    coverable[mask] = max_x - min_x <= w + 1e-9 && max_y - min_y <= h + 1e-9;
  }
  std::vector<int> best(full + 1, 1 << 20);
  best[0] = 0;
  for (int mask = 1; mask <= full; ++mask) {
    const int low = mask & -mask;
    for (int sub = mask; sub > 0; sub = (sub - 1) & mask) {
      if ((sub & low) && coverable[sub]) best[mask] = std::min(best[mask], best[mask ^ sub] + 1);
    }
  }
  return best[full];
}

void ExpectValidCover(const std::vector<ZoomHypothesis>& p, double zoom,
                      const std::vector<ZoomWindow>& windows) {
  std::vector<int> times(p.size(), 0);
  for (const ZoomWindow& win : windows) {
    EXPECT_NEAR(win.width, kWidth / zoom, 1e-9);
    EXPECT_NEAR(win.height, kHeight / zoom, 1e-9);
    EXPECT_GE(win.x0, 0.0);
    EXPECT_GE(win.y0, 0.0);
    EXPECT_LE(win.x0 + win.width, kWidth + 1e-9);
    EXPECT_LE(win.y0 + win.height, kHeight + 1e-9);
    EXPECT_FALSE(win.hypotheses.empty());
    std::set<int> ids;
    for (int k : win.hypotheses) {
      ++times[k];
      EXPECT_GE(p[k].x, win.x0 - 1e-9);
      EXPECT_LE(p[k].x, win.x0 + win.width + 1e-9);
      EXPECT_GE(p[k].y, win.y0 - 1e-9);
      EXPECT_LE(p[k].y, win.y0 + win.height + 1e-9);
      ids.insert(p[k].object_id);
    }
    EXPECT_EQ(std::vector<int>(ids.begin(), ids.end()), win.object_ids);
  }
  for (size_t k = 0; k < p.size(); ++k) EXPECT_EQ(times[k], 1) << "hypothesis " << k;
}

TEST(ZoomPlannerTest, GreedyWithinHarmonicBoundOfBruteForce) {
  std::mt19937 rng(4242);
  int equal = 0, trials = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = std::uniform_int_distribution<int>(1, 10)(rng);
    const double zoom = std::uniform_real_distribution<double>(1.5, 6.0)(rng);
    std::vector<ZoomHypothesis> p(n);
    for (ZoomHypothesis& h : p) {
      h.x = std::uniform_real_distribution<double>(0, kWidth)(rng);
      h.y = std::uniform_real_distribution<double>(0, kHeight)(rng);
      h.object_id = std::uniform_int_distribution<int>(0, 3)(rng);
      h.score = std::uniform_real_distribution<double>(0, 1)(rng);
    }
    const absl::StatusOr<std::vector<ZoomWindow>> windows =
        PlanZoomWindows(p, kWidth, kHeight, zoom);
    ASSERT_TRUE(windows.ok()) << windows.status();
    ExpectValidCover(p, zoom, *windows);
    const int optimum = BruteForceMinCover(p, zoom);
    double harmonic = 0.0;
    for (int k = 1; k <= n; ++k) harmonic += 1.0 / k;
    const int greedy = static_cast<int>(windows->size());
    EXPECT_GE(greedy, optimum);
    EXPECT_LE(greedy, optimum * harmonic + 1e-9) << "n=" << n << " zoom=" << zoom;
    ++trials;
    equal += greedy == optimum;
  }
  std::printf("zoom planner: greedy equals the brute-force optimum in %d/%d random cases\n", equal,
              trials);
}

TEST(ZoomPlannerTest, SeparatedClustersNeedOneWindowEach) {
  // Four clusters in the four quadrants, each tighter than a zoom-4 window
  // (160x120) and farther apart than one: the optimum is 4, greedy finds it.
  std::mt19937 rng(7);
  std::vector<ZoomHypothesis> p;
  const double centres[4][2] = {{80, 60}, {560, 60}, {80, 420}, {560, 420}};
  for (int c = 0; c < 4; ++c) {
    for (int k = 0; k < 3; ++k) {
      ZoomHypothesis h;
      h.x = centres[c][0] + std::uniform_real_distribution<double>(-40, 40)(rng);
      h.y = centres[c][1] + std::uniform_real_distribution<double>(-30, 30)(rng);
      h.object_id = k;
      p.push_back(h);
    }
  }
  const absl::StatusOr<std::vector<ZoomWindow>> windows = PlanZoomWindows(p, kWidth, kHeight, 4.0);
  ASSERT_TRUE(windows.ok()) << windows.status();
  EXPECT_EQ(windows->size(), 4u);
  EXPECT_EQ(BruteForceMinCover(p, 4.0), 4);
  ExpectValidCover(p, 4.0, *windows);
  // Three objects share each window.
  for (const ZoomWindow& w : *windows) EXPECT_EQ(w.object_ids, (std::vector<int>{0, 1, 2}));
}

TEST(ZoomPlannerTest, OneWindowWhenAllFitAndWindowsStayInside) {
  std::vector<ZoomHypothesis> p = {{0, 0, 1, 0.5, 0}, {50, 40, 2, 0.7, 0}};
  absl::StatusOr<std::vector<ZoomWindow>> windows = PlanZoomWindows(p, kWidth, kHeight, 2.0);
  ASSERT_TRUE(windows.ok());
  ASSERT_EQ(windows->size(), 1u);
  EXPECT_DOUBLE_EQ((*windows)[0].x0, 0.0);  // centring clamped at the image corner
  EXPECT_DOUBLE_EQ((*windows)[0].y0, 0.0);
  EXPECT_EQ((*windows)[0].object_ids, (std::vector<int>{1, 2}));
  // Corner point at the opposite corner.
  p = {{640, 480, 1, 1, 0}};
  windows = PlanZoomWindows(p, kWidth, kHeight, 3.0);
  ASSERT_TRUE(windows.ok());
  EXPECT_NEAR((*windows)[0].x0 + (*windows)[0].width, 640.0, 1e-9);
  // Zoom 1: the whole image, one window.
  EXPECT_EQ(PlanZoomWindows({{1, 1, 0, 0, 0}, {639, 479, 1, 0, 0}}, kWidth, kHeight, 1.0)->size(),
            1u);
  EXPECT_TRUE(PlanZoomWindows({}, kWidth, kHeight, 2.0)->empty());
}

TEST(ZoomPlannerTest, Errors) {
  EXPECT_EQ(PlanZoomWindows({}, kWidth, kHeight, 0.5).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(PlanZoomWindows({}, 0, kHeight, 2.0).status().code(),
            absl::StatusCode::kInvalidArgument);
  const absl::Status outside = PlanZoomWindows({{700, 10, 0, 0, 0}}, kWidth, kHeight, 2).status();
  EXPECT_NE(std::string(outside.message()).find("outside"), std::string::npos) << outside;
  EXPECT_EQ(
      PlanZoomWindows(std::vector<ZoomHypothesis>(kMaxZoomHypotheses + 1), kWidth, kHeight, 2.0)
          .status()
          .code(),
      absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE(SelectZoomLevels(-1.0).ok());
  EXPECT_FALSE(SelectZoomLevels(std::nan("")).ok());
  ZoomLevelOptions bad;
  bad.far_fill = 0.5;
  EXPECT_FALSE(SelectZoomLevels(5.0, bad).ok());
}

TEST(ZoomPlannerTest, LevelsFromRange) {
  // Near: no zoom.
  for (double r : {0.0, 0.5, 1.0}) {
    const auto levels = SelectZoomLevels(r);
    ASSERT_TRUE(levels.ok());
    ASSERT_EQ(levels->size(), 1u);
    EXPECT_DOUBLE_EQ((*levels)[0].zoom, 1.0);
  }
  // 1.2 m: view 1.07 m wide at zoom 1; only close (2.1x) is worth it.
  auto levels = SelectZoomLevels(1.2);
  ASSERT_TRUE(levels.ok());
  ASSERT_EQ(levels->size(), 1u);
  EXPECT_EQ((*levels)[0].level, ZoomLevel::kClose);
  EXPECT_NEAR((*levels)[0].zoom, 0.6 * 2 * 1.2 * std::tan(24.0 * M_PI / 180) / 0.3, 1e-9);
  // 5 m: all three levels, increasing zoom, 2.2x / 4.5x / 8.9x.
  levels = SelectZoomLevels(5.0);
  ASSERT_TRUE(levels.ok());
  ASSERT_EQ(levels->size(), 3u);
  EXPECT_EQ((*levels)[0].level, ZoomLevel::kFar);
  EXPECT_EQ((*levels)[2].level, ZoomLevel::kClose);
  EXPECT_NEAR((*levels)[0].zoom, 2.226, 1e-3);
  EXPECT_NEAR((*levels)[2].zoom, 8.904, 1e-3);
  // 30 m: clamped at max zoom 18, the levels that would repeat it are dropped.
  levels = SelectZoomLevels(30.0);
  ASSERT_TRUE(levels.ok());
  for (const ZoomLevelChoice& c : *levels) EXPECT_LE(c.zoom, 18.0);
  EXPECT_DOUBLE_EQ(levels->back().zoom, 18.0);
  for (size_t i = 1; i < levels->size(); ++i)
    EXPECT_GE(levels->at(i).zoom, levels->at(i - 1).zoom * 1.3);
  // More levels with range, never fewer.
  size_t previous = 0;
  for (double r = 0.5; r <= 6.0; r += 0.25) {
    const size_t count = SelectZoomLevels(r)->size();
    if (r > 1.0) {
      EXPECT_GE(count, previous) << r;
    }
    previous = count;
  }
}

TEST(ZoomPlannerTest, StepsCombineObjectsPerLevel) {
  // Two objects' hypotheses close together at 5 m, one far away at 5.2 m,
  // one within reach.
  std::vector<ZoomHypothesis> p = {{300, 200, 1, 0.9, 5.0},
                                   {320, 210, 2, 0.8, 5.0},
                                   {600, 450, 1, 0.5, 5.2},
                                   {50, 50, 3, 0.4, 0.8}};
  const absl::StatusOr<std::vector<ZoomStep>> steps = PlanZoomSteps(p, kWidth, kHeight);
  ASSERT_TRUE(steps.ok()) << steps.status();
  int far_steps = 0;
  bool shared = false, near_unzoomed = false;
  for (const ZoomStep& s : *steps) {
    EXPECT_GE(s.window.x0, 0);
    EXPECT_LE(s.window.x0 + s.window.width, kWidth + 1e-9);
    if (s.level == ZoomLevel::kFar) ++far_steps;
    if (s.window.object_ids == std::vector<int>{1, 2}) shared = true;
    if (s.zoom == 1.0 && s.window.hypotheses == std::vector<int>{3}) near_unzoomed = true;
  }
  EXPECT_TRUE(shared);
  EXPECT_TRUE(near_unzoomed);
  EXPECT_GE(far_steps, 1);
  // Levels are in order far, intermediate, close.
  for (size_t i = 1; i < steps->size(); ++i) {
    EXPECT_LE(static_cast<int>((*steps)[i - 1].level), static_cast<int>((*steps)[i].level));
  }
}

}  // namespace
}  // namespace seekmap::vision
