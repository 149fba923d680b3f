// RFCH detector speed (seed: 3-10 Hz at 320x240 on a 3 GHz PC). Baseline in
// the same run: BM_VotesNaive builds each window's histogram from its
// pixels; BM_Votes uses the cell-block decomposition with run-pair counts
// (rfch_detector.h). Both are single-threaded; the ratio naive/fast printed
// at the end is of thread CPU time (robust against other load on the
// machine), as are the shares of the one-object pipeline. OpenCV's own
// threads are off (main), so one-core figures are one core. The heap keeps
// freed memory for reuse as in seekmapd (core/common/heap_policy.h);
// --glibc-default-heap leaves glibc's default (freed blocks of 128 KiB and
// more go back to the kernel at once) to show what that costs.
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <random>
#include <string>

#include "benchmark/benchmark.h"
#include "core/common/check.h"
#include "core/common/heap_policy.h"
#include "core/vision/rfch_detector.h"
#include "core/vision/shape_score.h"
#include "opencv2/core/utility.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace seekmap::vision {
namespace {

// A photo-like scene: smooth colour blobs plus noise, and an object made
// of a part of it (so that the object's clusters match part of the scene,
// as in a real search; a random object would make every pixel background).
cv::Mat Scene(int w, int h, uint64_t seed) {
  std::mt19937_64 rng(seed);
  cv::Mat small(h / 16, w / 16, CV_8UC3);
  for (int y = 0; y < small.rows; ++y) {
    for (int x = 0; x < small.cols * 3; ++x) small.ptr<uint8_t>(y)[x] = rng() & 255;
  }
  cv::Mat scene;
  cv::resize(small, scene, cv::Size(w, h), 0, 0, cv::INTER_CUBIC);
  cv::Mat noise(h, w, CV_8UC3);
  cv::randn(noise, 0, 12);
  scene += noise;
  return scene;
}

// KO8 (datasets.md section 1) when present: the 8 training images (objects
// 8 and 9 = the first two again with another k-means seed) and a cup scene,
// halved to 320x240 as the plain protocol; synthetic images otherwise.
std::string Ko8Dir() {
  const char* env = std::getenv("SEEKMAP_DATA");
  const std::string root = env != nullptr && env[0] != '\0' ? env : SEEKMAP_DATA_DEFAULT;
  return root + "/objects/ko8_single/single";
}
constexpr const char* kKo8Objects[] = {"cup",      "bakingpan", "colander", "pitcher",
                                       "saucepan", "scissors",  "shaker",   "thermos"};

bool UseKo8() {
  static const bool use = !cv::imread(Ko8Dir() + "/test/cup/cup_001.jpg").empty();
  return use;
}

cv::Mat Half(const cv::Mat& m, int interpolation) {
  cv::Mat out;
  cv::resize(m, out, cv::Size(m.cols / 2, m.rows / 2), 0, 0, interpolation);
  return out;
}

// Models at the scale of a scene of width `width` (training photos are 640 wide).
const ObjectModel& Model(int index, int width = 320) {
  static std::map<int, std::vector<ObjectModel>>* models =
      new std::map<int, std::vector<ObjectModel>>;
  std::vector<ObjectModel>& list = (*models)[width];
  if (list.empty()) {
    for (int i = 0; i < 10; ++i) {
      cv::Mat train, mask;
      RfchOptions options;  // N = 80, d_max = 10
      options.kmeans.seed = i / 8;
      if (UseKo8()) {
        const std::string name = kKo8Objects[i % 8];
        train = cv::imread(Ko8Dir() + "/train/" + name + "/" + name + ".jpg");
        mask = cv::imread(Ko8Dir() + "/train/" + name + "/" + name + "_mask.png",
                          cv::IMREAD_GRAYSCALE);
        if (width == 320) {
          train = Half(train, cv::INTER_AREA);
          mask = Half(mask, cv::INTER_NEAREST);
        }
      } else {
        train = Scene(width, width * 3 / 4, 100 + i);
        mask = cv::Mat::zeros(train.size(), CV_8UC1);
        mask(cv::Rect(width / 3 + 5 * i, width / 4, width / 3, width / 4)).setTo(255);
      }
      absl::StatusOr<ObjectModel> m = TrainObjectModel("object" + std::to_string(i), train, mask,
                                                       *ParseDescriptorSet("6d"), options);
      SEEKMAP_CHECK_OK(m.status());
      list.push_back(*std::move(m));
    }
  }
  return list[index];
}

const cv::Mat& TestScene(int width) {
  static cv::Mat s640 = [] {
    if (UseKo8()) return cv::imread(Ko8Dir() + "/test/cup/cup_001.jpg");
    cv::Mat s = Scene(640, 480, 7);
    Scene(640, 480, 100)(cv::Rect(213, 160, 213, 160)).copyTo(s(cv::Rect(360, 240, 213, 160)));
    return s;
  }();
  static cv::Mat s320 = Half(s640, cv::INTER_AREA);
  return width == 320 ? s320 : s640;
}

const LabelImage& Labels() {
  static LabelImage labels = [] {
    LabelImage l;
    const DescriptorImage d = *ComputeDescriptors(TestScene(320), Model(0).descriptors);
    Quantiser(Model(0).clusters).Quantise(d.data.data(), d.width, d.height, &l);
    return l;
  }();
  return labels;
}

double ThreadCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Thread CPU seconds per call, set by the benchmarks below.
double g_fast_seconds = 0, g_naive_seconds = 0, g_descriptor_seconds = 0, g_quantise_seconds = 0;
VoteStats g_stats;  // of the last BM_Votes320 call

// The whole pipeline of one object at 320x240: descriptors, quantisation, votes.
void BM_OneObject320(benchmark::State& state) {
  const ObjectModel& model = Model(0);
  const DetectorOptions options;
  for (auto _ : state) {
    const DescriptorImage d = *ComputeDescriptors(TestScene(320), model.descriptors);
    LabelImage l;
    Quantiser(model.clusters).Quantise(d.data.data(), d.width, d.height, &l);
    VoteMatrix v = ComputeVotes(l, model, options);
    benchmark::DoNotOptimize(v.votes.data());
  }
}
BENCHMARK(BM_OneObject320)->Unit(benchmark::kMillisecond);

// Shares of BM_OneObject320.
void BM_Descriptors320(benchmark::State& state) {
  const double start = ThreadCpuSeconds();
  for (auto _ : state) {
    DescriptorImage d = *ComputeDescriptors(TestScene(320), Model(0).descriptors);
    benchmark::DoNotOptimize(d.data.data());
  }
  g_descriptor_seconds = (ThreadCpuSeconds() - start) / state.iterations();
}
BENCHMARK(BM_Descriptors320)->Unit(benchmark::kMillisecond);

void BM_Quantise320(benchmark::State& state) {
  const DescriptorImage d = *ComputeDescriptors(TestScene(320), Model(0).descriptors);
  const double start = ThreadCpuSeconds();
  for (auto _ : state) {
    LabelImage l;
    Quantiser(Model(0).clusters).Quantise(d.data.data(), d.width, d.height, &l);
    benchmark::DoNotOptimize(l.labels.data());
  }
  g_quantise_seconds = (ThreadCpuSeconds() - start) / state.iterations();
  int fg = 0;
  for (const int16_t v : Labels().labels) fg += v >= 0;
  state.counters["object_px_share"] = static_cast<double>(fg) / Labels().labels.size();
}
BENCHMARK(BM_Quantise320)->Unit(benchmark::kMillisecond);

void BM_QuantiseExhaustive320(benchmark::State& state) {
  const DescriptorImage d = *ComputeDescriptors(TestScene(320), Model(0).descriptors);
  for (auto _ : state) {
    std::vector<int16_t> l(static_cast<size_t>(d.width) * d.height);
    for (size_t i = 0; i < l.size(); ++i) {
      l[i] = static_cast<int16_t>(NearestContainingCluster(Model(0).clusters, &d.data[i * d.dims]));
    }
    benchmark::DoNotOptimize(l.data());
  }
}
BENCHMARK(BM_QuantiseExhaustive320)->Unit(benchmark::kMillisecond);

// Histograms + matching (the vote matrix from a label image).
void BM_Votes320(benchmark::State& state) {
  const LabelImage& labels = Labels();
  const double start = ThreadCpuSeconds();
  for (auto _ : state) {
    VoteMatrix v = ComputeVotes(labels, Model(0), DetectorOptions());
    benchmark::DoNotOptimize(v.votes.data());
  }
  g_fast_seconds = (ThreadCpuSeconds() - start) / state.iterations();
  VoteMatrix v = ComputeVotes(labels, Model(0), DetectorOptions(), &g_stats);
  benchmark::DoNotOptimize(v.votes.data());
  state.counters["runs"] = static_cast<double>(g_stats.runs);
  state.counters["run_pairs"] = static_cast<double>(g_stats.run_pairs);
  state.counters["block_entries"] = static_cast<double>(g_stats.block_entries);
}
BENCHMARK(BM_Votes320)->Unit(benchmark::kMillisecond);

void BM_VotesNaive320(benchmark::State& state) {
  const LabelImage& labels = Labels();
  const double start = ThreadCpuSeconds();
  for (auto _ : state) {
    VoteMatrix v = ComputeVotesNaive(labels, Model(0), DetectorOptions());
    benchmark::DoNotOptimize(v.votes.data());
  }
  g_naive_seconds = (ThreadCpuSeconds() - start) / state.iterations();
}
BENCHMARK(BM_VotesNaive320)->Unit(benchmark::kMillisecond);

// The edge-shape re-ranking of rfch+ and seekmapd (shape_score.h), one
// object at 320x240: the scene's orientation maps (once per scene, shared
// by all objects) and the re-ranking of one vote matrix (per object).
const ShapeModel& Shape0() {
  static const ShapeModel shape = [] {
    cv::Mat train, mask;
    if (UseKo8()) {
      train = Half(cv::imread(Ko8Dir() + "/train/cup/cup.jpg"), cv::INTER_AREA);
      mask = Half(cv::imread(Ko8Dir() + "/train/cup/cup_mask.png", cv::IMREAD_GRAYSCALE),
                  cv::INTER_NEAREST);
    } else {
      train = Scene(320, 240, 100);
      mask = cv::Mat::zeros(train.size(), CV_8UC1);
      mask(cv::Rect(320 / 3, 320 / 4, 320 / 3, 320 / 4)).setTo(255);
    }
    absl::StatusOr<ShapeModel> m = TrainShapeModel(train, mask);
    SEEKMAP_CHECK_OK(m.status());
    return *std::move(m);
  }();
  return shape;
}

double g_shape_scene_seconds = 0, g_rerank_seconds = 0;

void BM_ShapeScene320(benchmark::State& state) {
  const double start = ThreadCpuSeconds();
  for (auto _ : state) {
    ShapeScene scene(TestScene(320));
    benchmark::DoNotOptimize(&scene);
  }
  g_shape_scene_seconds = (ThreadCpuSeconds() - start) / state.iterations();
}
BENCHMARK(BM_ShapeScene320)->Unit(benchmark::kMillisecond);

void BM_ShapeRerank320(benchmark::State& state) {
  const VoteMatrix votes = ComputeVotes(Labels(), Model(0), DetectorOptions());
  const ShapeScene scene(TestScene(320));
  const double start = ThreadCpuSeconds();
  for (auto _ : state) {
    RerankedHypothesis h = RerankByShape(votes, scene, Shape0(), ShapeRerankOptions());
    benchmark::DoNotOptimize(&h);
  }
  g_rerank_seconds = (ThreadCpuSeconds() - start) / state.iterations();
}
BENCHMARK(BM_ShapeRerank320)->Unit(benchmark::kMillisecond);

// A scene without object pixels: empty blocks, so (for intersection, which
// matches only non-zero bins) the fixed per-call cost.
void BM_VotesMatchOnly320(benchmark::State& state) {
  LabelImage empty = Labels();
  std::fill(empty.labels.begin(), empty.labels.end(), static_cast<int16_t>(kBackgroundLabel));
  for (auto _ : state) {
    VoteMatrix v = ComputeVotes(empty, Model(0), DetectorOptions());
    benchmark::DoNotOptimize(v.votes.data());
  }
}
BENCHMARK(BM_VotesMatchOnly320)->Unit(benchmark::kMillisecond);

// Ten objects (one descriptor set) at 640x480, split over state.range(0) threads.
void BM_TenObjects640(benchmark::State& state) {
  RfchDetector detector{DetectorOptions()};
  std::vector<std::string> names;
  for (int i = 0; i < 10; ++i) {
    SEEKMAP_CHECK_OK(detector.AddObject(Model(i, 640)));
    names.push_back(Model(i, 640).name);
  }
  for (auto _ : state) {
    auto d = detector.Detect(TestScene(640), names, static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(d->data());
  }
}
BENCHMARK(BM_TenObjects640)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace seekmap::vision

int main(int argc, char** argv) {
  // OpenCV (descriptors) would otherwise run its filters on its own worker
  // threads, whose time the thread CPU clock of the caller does not see:
  // every figure here is for the threads the detector is given.
  cv::setNumThreads(1);
  bool default_heap = false;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--glibc-default-heap") {
      default_heap = true;
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      break;
    }
  }
  if (!default_heap && !seekmap::KeepFreedMemory()) {
    std::fprintf(stderr, "warning: mallopt failed\n");
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  using seekmap::vision::g_fast_seconds;
  using seekmap::vision::g_naive_seconds;
  std::printf("heap: %s\n", default_heap ? "glibc default (--glibc-default-heap)"
                                         : "freed memory kept (KeepFreedMemory, as seekmapd)");
  std::printf("input: %s\n", seekmap::vision::UseKo8() ? "KO8 cup_001 scene, KO8 training images"
                                                       : "synthetic (KO8 not found)");
  using seekmap::vision::g_descriptor_seconds;
  using seekmap::vision::g_quantise_seconds;
  using seekmap::vision::g_stats;
  if (g_fast_seconds > 0 && g_naive_seconds > 0) {
    std::printf(
        "vote matrix 320x240 (6D, N=80, d_max=10, window 40/20), thread CPU time: fast %.3f ms "
        "(%.0f Hz), naive %.3f ms, naive/fast = %.1fx\n",
        1e3 * g_fast_seconds, 1.0 / g_fast_seconds, 1e3 * g_naive_seconds,
        g_naive_seconds / g_fast_seconds);
    const double votes =
        g_stats.setup_seconds + g_stats.histogram_seconds + g_stats.matching_seconds;
    std::printf(
        "vote matrix phases (one call): set-up %.3f ms (%.0f%%), histogram %.3f ms (%.0f%%), "
        "matching %.3f ms (%.0f%%)\n",
        1e3 * g_stats.setup_seconds, 100 * g_stats.setup_seconds / votes,
        1e3 * g_stats.histogram_seconds, 100 * g_stats.histogram_seconds / votes,
        1e3 * g_stats.matching_seconds, 100 * g_stats.matching_seconds / votes);
    if (g_descriptor_seconds > 0 && g_quantise_seconds > 0) {
      const double total = g_descriptor_seconds + g_quantise_seconds + g_fast_seconds;
      std::printf(
          "one object 320x240: descriptors %.3f ms (%.0f%%), quantisation %.3f ms (%.0f%%), "
          "histogram %.0f%%, matching %.0f%% (of %.3f ms)\n",
          1e3 * g_descriptor_seconds, 100 * g_descriptor_seconds / total, 1e3 * g_quantise_seconds,
          100 * g_quantise_seconds / total,
          100 * g_fast_seconds * (g_stats.setup_seconds + g_stats.histogram_seconds) / votes /
              total,
          100 * g_fast_seconds * g_stats.matching_seconds / votes / total, 1e3 * total);
    }
  }
  using seekmap::vision::g_rerank_seconds;
  using seekmap::vision::g_shape_scene_seconds;
  if (g_shape_scene_seconds > 0 && g_rerank_seconds > 0) {
    std::printf(
        "edge-shape re-ranking 320x240, thread CPU time: scene maps %.3f ms (once per scene), "
        "re-ranking %.3f ms per object\n",
        1e3 * g_shape_scene_seconds, 1e3 * g_rerank_seconds);
  }
  return 0;
}
