#include "core/vision/rfch_detector.h"

#include <random>

#include "gtest/gtest.h"
#include "opencv2/imgproc.hpp"

namespace seekmap::vision {
namespace {

// A model with n clusters and a random normalised histogram; only the
// cluster count matters to the vote computation.
// zero_fraction of the bins are left empty (label pairs the object lacks).
ObjectModel RandomModel(int n, int d_max, uint64_t seed, double zero_fraction = 0.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  ObjectModel m;
  m.name = "random";
  m.d_max_px = d_max;
  m.clusters.dims = 1;
  m.clusters.centres.assign(n, 0.0f);
  m.clusters.radius_sq.assign(n, 1.0f);
  m.histogram.resize(NumPairBins(n));
  double sum = 0;
  for (float& h : m.histogram) {
    h = u(rng) < zero_fraction ? 0.0f : static_cast<float>(rng() % 1000);
    sum += h;
  }
  for (float& h : m.histogram) h = static_cast<float>(h / sum * 0.7);
  m.object_width = 90;
  m.object_height = 70;
  return m;
}

// noise: the share of pixels with a random label instead of their patch's.
LabelImage RandomLabels(int w, int h, int n, double background, uint64_t seed, double noise = 0.3) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  LabelImage l;
  l.width = w;
  l.height = h;
  l.labels.resize(static_cast<size_t>(w) * h);
  // Blocky labels (like real scenes) plus per-pixel noise.
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int patch = static_cast<int>((x / 7) * 31 + (y / 5) * 17) % n;
      const int label = u(rng) < noise ? static_cast<int>(rng() % n) : patch;
      const bool bg = background >= 1.0 || u(rng) < background;
      l.labels[static_cast<size_t>(y) * w + x] =
          static_cast<int16_t>(bg ? kBackgroundLabel : label);
    }
  }
  return l;
}

struct Case {
  int n, d_max, window, step, width, height;
  Similarity similarity;
  SceneWeighting scene_ratio;
  int window_h = 0;
};

TEST(RfchDetectorTest, FastVotesEqualNaiveVotesExactly) {
  const Case cases[] = {
      {80, 10, 40, 20, 320, 240, Similarity::kIntersection, SceneWeighting::kNone},
      {40, 10, 40, 20, 173, 131, Similarity::kChiSquare, SceneWeighting::kNone},  // ragged border
      {20, 0, 40, 20, 160, 120, Similarity::kIntersection,
       SceneWeighting::kNone},  // label histogram
      {30, 25, 60, 20, 140, 100, Similarity::kIntersection,
       SceneWeighting::kNone},  // 3x3 cells, reach 2
      {30, 7, 40, 10, 150, 110, Similarity::kIntersection,
       SceneWeighting::kNone},  // 4x4 cells, reach 1
      {30, 7, 40, 10, 150, 110, Similarity::kIntersection, SceneWeighting::kRatio},
      {80, 10, 40, 20, 160, 120, Similarity::kIntersection, SceneWeighting::kContrast},
      {30, 10, 60, 20, 170, 130, Similarity::kIntersection, SceneWeighting::kNone, 40},   // 3x2
      {30, 10, 20, 20, 170, 130, Similarity::kIntersection, SceneWeighting::kRatio, 60},  // 1x3
  };
  uint64_t seed = 11;
  for (const Case& c : cases) {
    const ObjectModel model = RandomModel(c.n, c.d_max, seed++);
    const LabelImage labels = RandomLabels(c.width, c.height, c.n, 0.4, seed++);
    DetectorOptions options;
    options.window_px = c.window;
    options.step_px = c.step;
    options.similarity = c.similarity;
    options.scene_ratio = c.scene_ratio;
    options.window_height_px = c.window_h;
    const VoteMatrix fast = ComputeVotes(labels, model, options);
    const VoteMatrix naive = ComputeVotesNaive(labels, model, options);
    ASSERT_EQ(fast.rows, naive.rows);
    ASSERT_EQ(fast.cols, naive.cols);
    ASSERT_EQ(fast.rows, (c.height - options.WindowHeight()) / c.step + 1);
    ASSERT_EQ(fast.votes, naive.votes)
        << "n " << c.n << " d_max " << c.d_max << " ratio " << static_cast<int>(c.scene_ratio);
    double max_vote = 0;
    for (const float v : fast.votes) max_vote = std::max<double>(max_vote, v);
    EXPECT_GT(max_vote, 0.0);
  }
}

// The run-length path: long runs (no noise, runs as long as a cell), short
// ones (all noise), models lacking most label pairs (the skipped bins of
// intersection), backgrounds from none to all, d_max beyond the cell reach
// (pairs between cells no window holds), steps that do not divide the image.
TEST(RfchDetectorTest, FastVotesEqualNaiveVotesOnRunsSparseModelsAndBackground) {
  struct RunCase {
    int n, d_max, window, step, width, height;
    Similarity similarity;
    SceneWeighting scene_ratio;
    double background, noise, zero_fraction;
  };
  const RunCase cases[] = {
      {80, 10, 40, 20, 320, 240, Similarity::kIntersection, SceneWeighting::kNone, 0.6, 0.3, 0.7},
      {80, 10, 40, 20, 161, 127, Similarity::kIntersection, SceneWeighting::kNone, 0.0, 0.0, 0.3},
      {12, 10, 40, 20, 161, 127, Similarity::kIntersection, SceneWeighting::kContrast, 0.1, 0.0,
       0.5},
      {50, 10, 40, 20, 150, 100, Similarity::kChiSquare, SceneWeighting::kNone, 0.3, 1.0, 0.5},
      {30, 25, 40, 20, 150, 110, Similarity::kIntersection, SceneWeighting::kNone, 0.2, 0.1,
       0.2},  // reach 1 < ceil(25 / 20)
      {30, 13, 24, 8, 101, 77, Similarity::kIntersection, SceneWeighting::kRatio, 0.4, 0.2,
       0.4},  // 3x3 cells of 8 px, reach 2
      {30, 3, 12, 4, 64, 48, Similarity::kIntersection, SceneWeighting::kNone, 0.5, 0.5, 0.9},
      {20, 0, 40, 20, 120, 100, Similarity::kIntersection, SceneWeighting::kNone, 0.3, 0.0, 0.5},
      {20, 10, 40, 20, 120, 100, Similarity::kIntersection, SceneWeighting::kNone, 0.97, 0.3, 0.0},
      // Only 1 px runs and no background (a run per pixel) with d_max 30:
      // up to 61 candidates per row, i.e. several blocks of them.
      {80, 30, 40, 10, 97, 83, Similarity::kIntersection, SceneWeighting::kNone, 0.0, 1.0, 0.2},
      {30, 30, 20, 10, 91, 67, Similarity::kChiSquare, SceneWeighting::kNone, 0.0, 1.0,
       0.0},  // reach 1 < ceil(30 / 10): candidate intervals cut at the reach
  };
  uint64_t seed = 101;
  for (const RunCase& c : cases) {
    const ObjectModel model = RandomModel(c.n, c.d_max, seed++, c.zero_fraction);
    const LabelImage labels = RandomLabels(c.width, c.height, c.n, c.background, seed++, c.noise);
    DetectorOptions options;
    options.window_px = c.window;
    options.step_px = c.step;
    options.similarity = c.similarity;
    options.scene_ratio = c.scene_ratio;
    VoteStats stats;
    const VoteMatrix fast = ComputeVotes(labels, model, options, &stats);
    const VoteMatrix naive = ComputeVotesNaive(labels, model, options);
    ASSERT_EQ(fast.rows, naive.rows);
    ASSERT_EQ(fast.cols, naive.cols);
    ASSERT_GT(fast.votes.size(), 0u);
    EXPECT_EQ(fast.votes, naive.votes) << "n " << c.n << " d_max " << c.d_max << " step " << c.step
                                       << " background " << c.background;
    EXPECT_GT(stats.runs, 0);
  }
  // All background: every vote 0.
  const ObjectModel model = RandomModel(10, 10, 7);
  const LabelImage empty = RandomLabels(100, 80, 10, 1.0, 8);
  const VoteMatrix v = ComputeVotes(empty, model, DetectorOptions());
  EXPECT_EQ(v.votes, ComputeVotesNaive(empty, model, DetectorOptions()).votes);
  for (const float x : v.votes) EXPECT_EQ(x, 0.0f);
}

// The scratch holds a counter per ordered label pair and cell offset: a
// model with 4096 clusters and d_max beyond the step would need 2^29.5 of
// them and is refused with the reason, by the detector as by the check.
TEST(RfchDetectorTest, ModelsTooLargeForTheVoteScratchAreRefused) {
  const ObjectModel ok = RandomModel(80, 10, 3);
  EXPECT_TRUE(CheckVoteScratch(ok, DetectorOptions()).ok());
  ObjectModel big = ok;
  big.name = "big";
  big.d_max_px = 64;
  big.clusters.centres.assign(4096, 0.0f);
  big.clusters.radius_sq.assign(4096, 1.0f);
  const absl::Status s = CheckVoteScratch(big, DetectorOptions());
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("4096 clusters with d_max 64"), std::string::npos) << s;
  big.d_max_px = 20;  // reach 1: 6 x 2^24 counters
  EXPECT_TRUE(CheckVoteScratch(big, DetectorOptions()).ok());
  big.d_max_px = 64;
  RfchDetector detector{DetectorOptions()};
  EXPECT_EQ(detector.AddObject(big).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(detector.AddObject(ok).ok());
}

TEST(RfchDetectorTest, EmptyMatrixWhenTheSceneIsSmallerThanTheWindow) {
  const ObjectModel model = RandomModel(10, 10, 1);
  const LabelImage labels = RandomLabels(30, 30, 10, 0.2, 2);
  const VoteMatrix v = ComputeVotes(labels, model, DetectorOptions());
  EXPECT_EQ(v.rows * v.cols, 0);
  EXPECT_TRUE(std::isinf(Strongest(v).score));
}

// A textured, multi-coloured object pasted into random clutter.
cv::Mat ObjectImage(uint64_t seed) {
  cv::Mat obj(60, 80, CV_8UC3);
  std::mt19937_64 rng(seed);
  const cv::Scalar colours[4] = {{20, 40, 220}, {30, 200, 240}, {200, 60, 20}, {40, 180, 40}};
  for (int y = 0; y < obj.rows; ++y) {
    for (int x = 0; x < obj.cols; ++x) {
      const cv::Scalar& c = colours[((x / 10) + (y / 12)) % 4];
      obj.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>(c[0] + rng() % 10),
                                          static_cast<uint8_t>(c[1] + rng() % 10),
                                          static_cast<uint8_t>(c[2] + rng() % 10));
    }
  }
  return obj;
}

cv::Mat Clutter(int w, int h, uint64_t seed) {
  cv::Mat img(h, w, CV_8UC3);
  std::mt19937_64 rng(seed);
  for (int y = 0; y < h; y += 8) {
    for (int x = 0; x < w; x += 8) {
      // Greyish clutter blocks: unlike the saturated object colours.
      const int v = static_cast<int>(rng() % 200) + 30;
      const int t = static_cast<int>(rng() % 30);
      img(cv::Rect(x, y, std::min(8, w - x), std::min(8, h - y)))
          .setTo(cv::Scalar(v, v + t / 2, v + t));
    }
  }
  return img;
}

TEST(RfchDetectorTest, FindsAnObjectAtItsKnownPosition) {
  const cv::Mat object = ObjectImage(3);
  cv::Mat train = Clutter(200, 150, 4);
  cv::Mat mask = cv::Mat::zeros(train.size(), CV_8UC1);
  object.copyTo(train(cv::Rect(60, 45, 80, 60)));
  mask(cv::Rect(60, 45, 80, 60)).setTo(255);
  RfchOptions options;
  options.kmeans.num_clusters = 30;
  absl::StatusOr<ObjectModel> model =
      TrainObjectModel("box", train, mask, *ParseDescriptorSet("6d"), options);
  ASSERT_TRUE(model.ok()) << model.status();
  // Training leaves the caller's image alone (a cv::Mat::zeros assignment to
  // a shared header once blackened it in place).
  EXPECT_EQ(cv::norm(train(cv::Rect(60, 45, 80, 60)), object, cv::NORM_INF), 0.0);
  EXPECT_EQ(model->object_width, 80);
  EXPECT_EQ(model->object_height, 60);
  EXPECT_GT(model->threshold, 0.0);

  RfchDetector detector{DetectorOptions()};
  ASSERT_TRUE(detector.AddObject(*model).ok());
  EXPECT_FALSE(detector.AddObject(*model).ok());  // duplicate name
  for (const auto& [x0, y0] : std::vector<std::pair<int, int>>{{200, 140}, {20, 30}, {230, 10}}) {
    cv::Mat scene = Clutter(320, 240, 5 + x0);
    object.copyTo(scene(cv::Rect(x0, y0, 80, 60)));
    absl::StatusOr<std::vector<Detection>> d = detector.Detect(scene, {"box"}, 2);
    ASSERT_TRUE(d.ok()) << d.status();
    ASSERT_EQ(d->size(), 1u);
    const Hypothesis& h = (*d)[0].strongest;
    EXPECT_GE(h.x, x0);
    EXPECT_LE(h.x, x0 + 80);
    EXPECT_GE(h.y, y0);
    EXPECT_LE(h.y, y0 + 60);
    ASSERT_FALSE((*d)[0].hypotheses.empty());
    EXPECT_DOUBLE_EQ((*d)[0].hypotheses[0].score, h.score);
  }
  EXPECT_EQ(detector.Detect(Clutter(320, 240, 1), {"nope"}).status().code(),
            absl::StatusCode::kNotFound);
}

TEST(RfchDetectorTest, ObjectSizedWindowAndOptionChecks) {
  ObjectModel model = RandomModel(10, 10, 1);
  DetectorOptions options;
  options.window_object_fraction = 0.5;
  const DetectorOptions e = EffectiveOptions(model, options);  // 0.5 * 70 = 35 -> 32
  EXPECT_EQ(e.window_px, 32);
  EXPECT_EQ(e.step_px, 16);
  std::string error;
  EXPECT_TRUE(e.IsValid(&error));
  options.window_object_shape = true;  // 45 x 35 -> 48 x 32
  const DetectorOptions r = EffectiveOptions(model, options);
  EXPECT_EQ(r.window_px, 48);
  EXPECT_EQ(r.window_height_px, 32);
  EXPECT_EQ(r.step_px, 16);
  options.window_object_shape = false;
  options = DetectorOptions();
  options.step_px = 15;
  EXPECT_FALSE(options.IsValid(&error));
}

TEST(RfchDetectorTest, ParallelForVisitsEveryIndexOnce) {
  std::vector<int> hits(37, 0);
  ParallelFor(37, 3, [&](int i) { hits[i]++; });
  for (int h : hits) EXPECT_EQ(h, 1);
}

}  // namespace
}  // namespace seekmap::vision
