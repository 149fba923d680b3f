#include "core/vision/kmeans.h"

#include <algorithm>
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

// Hand-made clusters: every channel count (1 and 2 grid axes, the SIMD
// path, beyond kMaxDims the scalar one), duplicate centres (a tie: the
// lower index wins) and nested radii.
TEST(KMeansTest, QuantiserAgreesWithReferenceOnTiesAndAnyChannelCount) {
  std::mt19937_64 rng(17);
  for (const int dims : {1, 2, 3, 4, 5, 6, 9, 10, 40}) {
    Clusters c;
    c.dims = dims;
    const int k = 37;
    for (int i = 0; i < k; ++i) {
      for (int d = 0; d < dims; ++d) {
        // Clusters 2i + 1 copy the centre of 2i (ties).
        const float x = i % 2 == 1 ? c.centres[(i - 1) * dims + d]
                                   : static_cast<float>(rng() % 200) + 28.0f + 0.25f * (i % 4);
        c.centres.push_back(x);
      }
      c.radius_sq.push_back(static_cast<float>(400 + rng() % 4000) * dims / 6.0f);
    }
    const Quantiser q(c);
    std::vector<uint8_t> image;  // the samples as a 20000 x 1 descriptor image
    std::vector<int16_t> expected;
    for (int i = 0; i < 20000; ++i) {
      std::vector<uint8_t> v(dims);
      const int near = static_cast<int>(rng() % k);
      for (int d = 0; d < dims; ++d) {
        const int jitter = static_cast<int>(rng() % 41) - 20;
        const int x = i % 3 == 0 ? static_cast<int>(rng() & 255)
                                 : static_cast<int>(c.centres[near * dims + d]) + jitter;
        v[d] = static_cast<uint8_t>(std::clamp(x, 0, 255));
      }
      ASSERT_EQ(q.Label(v.data()), NearestContainingCluster(c, v.data()))
          << "dims " << dims << " sample " << i;
      image.insert(image.end(), v.begin(), v.end());
      expected.push_back(static_cast<int16_t>(NearestContainingCluster(c, v.data())));
    }
    LabelImage labels;
    q.Quantise(image.data(), 20000, 1, &labels);
    EXPECT_EQ(labels.labels, expected) << "dims " << dims;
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
