#include "core/vision/kmeans.h"

#include <cmath>
#include <random>
#include <set>

#include "core/vision/rfch.h"
#include "gtest/gtest.h"

namespace seekmap::vision {
namespace {

// Three tight blobs in 3-D.
std::vector<uint8_t> Blobs(int per_blob, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, 2);
  const int centres[3][3] = {{30, 30, 30}, {200, 40, 90}, {100, 220, 160}};
  std::vector<uint8_t> out;
  for (const auto& c : centres) {
    for (int i = 0; i < per_blob; ++i) {
      for (int d = 0; d < 3; ++d) {
        out.push_back(static_cast<uint8_t>(std::clamp(std::lround(c[d] + noise(rng)), 0L, 255L)));
      }
    }
  }
  return out;
}

TEST(KMeansTest, FindsSeparatedBlobsAndRejectsFarPoints) {
  const std::vector<uint8_t> samples = Blobs(200, 1);
  KMeansOptions options;
  options.num_clusters = 3;
  absl::StatusOr<Clusters> c = KMeans(samples, 3, options);
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->size(), 3);
  std::set<int> labels;
  for (int i = 0; i < 3; ++i) labels.insert(NearestContainingCluster(*c, samples.data() + i * 600));
  EXPECT_EQ(labels.size(), 3u);  // one cluster per blob
  const uint8_t far[3] = {255, 255, 0};
  EXPECT_EQ(NearestContainingCluster(*c, far), kBackgroundLabel);
  // The radius limit is alpha x the mean member distance: most members inside.
  int inside = 0;
  for (size_t i = 0; i < samples.size(); i += 3) {
    inside += NearestContainingCluster(*c, samples.data() + i) != kBackgroundLabel;
  }
  EXPECT_GT(inside, 0.8 * 600);
}

TEST(KMeansTest, NoClusterStaysEmptyAndResultIsSeeded) {
  // Many clusters on few distinct values force empty clusters.
  std::vector<uint8_t> samples = Blobs(50, 2);
  KMeansOptions options;
  options.num_clusters = 40;
  absl::StatusOr<Clusters> a = KMeans(samples, 3, options);
  absl::StatusOr<Clusters> b = KMeans(samples, 3, options);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(a->centres, b->centres);
  for (int k = 0; k < a->size(); ++k) {
    EXPECT_GT(a->radius_sq[k], 0.0f);
    for (int d = 0; d < 3; ++d) {
      EXPECT_GE(a->Centre(k)[d], -1.0f);
      EXPECT_LE(a->Centre(k)[d], 256.0f);
    }
  }
  options.seed = 5;
  absl::StatusOr<Clusters> c = KMeans(samples, 3, options);
  ASSERT_TRUE(c.ok());
  EXPECT_NE(a->centres, c->centres);
}

TEST(KMeansTest, QuantiserAgreesWithReference) {
  std::mt19937_64 rng(3);
  std::vector<uint8_t> samples(6 * 2000);
  for (auto& v : samples) v = static_cast<uint8_t>(rng() % 120 + 40);
  KMeansOptions options;
  absl::StatusOr<Clusters> c = KMeans(samples, 6, options);
  ASSERT_TRUE(c.ok());
  const Quantiser q(*c);
  for (int i = 0; i < 20000; ++i) {
    uint8_t v[6];
    for (auto& x : v) x = static_cast<uint8_t>(rng() & 255);
    if (i % 2 == 0) {
      for (int d = 0; d < 6; ++d) v[d] = samples[(i % 2000) * 6 + d];
    }
    ASSERT_EQ(q.Label(v), NearestContainingCluster(*c, v)) << i;
  }
}

TEST(KMeansTest, RejectsBadInput) {
  KMeansOptions options;
  EXPECT_FALSE(KMeans(std::vector<uint8_t>(30, 1), 3, options).ok());  // 10 < 80 samples
  options.alpha = 0;
  EXPECT_FALSE(KMeans(std::vector<uint8_t>(3000, 1), 3, options).ok());
}

}  // namespace
}  // namespace seekmap::vision
