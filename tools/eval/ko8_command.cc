#include "tools/eval/ko8_command.h"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string_view>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "opencv2/core.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace seekmap::eval {
namespace {

namespace fs = std::filesystem;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

constexpr const char* kObjects[] = {"bakingpan", "colander", "cup",    "pitcher",
                                    "saucepan",  "scissors", "shaker", "thermos"};
// Mosaic protocol (datasets.md): 2x2 quadrants of 640x480.
constexpr int kQuadrantW = 640, kQuadrantH = 480;

absl::StatusOr<std::string> ReadText(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> SortedFiles(const std::string& dir, const std::string& ext) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

struct Ko8Scene {
  std::string object;
  std::string image;
  Ko8Box box;
};

}  // namespace

absl::StatusOr<Ko8Box> ParseKo8Box(const std::string& text) {
  std::string t = text;
  std::replace(t.begin(), t.end(), ',', ' ');
  std::istringstream in(t);
  double v[4];
  for (double& x : v) {
    std::string token;
    if (!(in >> token)) return absl::InvalidArgumentError("box needs 4 numbers: cx cy w h");
    char* end = nullptr;
    x = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size() || !std::isfinite(x)) {
      return absl::InvalidArgumentError(absl::StrCat("box: '", token, "' is not a number"));
    }
  }
  std::string extra;
  if (in >> extra) return absl::InvalidArgumentError("box: more than 4 numbers");
  if (v[2] <= 0 || v[3] <= 0) return absl::InvalidArgumentError("box: width/height must be > 0");
  return Ko8Box{v[0], v[1], v[2], v[3]};
}

absl::StatusOr<Ko8Report> RunKo8(const Ko8Options& options, std::FILE* progress,
                                 std::vector<DetectResult>* results_out) {
  const std::string single = (fs::path(options.data_dir) / "single").string();
  std::vector<DetectObject> objects;
  std::vector<Ko8Scene> scenes;
  for (const char* name : kObjects) {
    const fs::path train = fs::path(single) / "train" / name;
    objects.push_back({name, (train / (std::string(name) + ".jpg")).string(),
                       (train / (std::string(name) + "_mask.png")).string()});
    std::vector<std::string> images =
        SortedFiles((fs::path(single) / "test" / name).string(), ".jpg");
    if (images.empty()) {
      return absl::NotFoundError(absl::StrCat("no test images in ", single, "/test/", name));
    }
    if (options.max_scenes_per_object > 0 &&
        images.size() > static_cast<size_t>(options.max_scenes_per_object)) {
      images.resize(options.max_scenes_per_object);
    }
    for (const std::string& image : images) {
      const std::string bbox = image.substr(0, image.size() - 4) + ".bbox";
      absl::StatusOr<std::string> text = ReadText(bbox);
      if (!text.ok()) return text.status();
      absl::StatusOr<Ko8Box> box = ParseKo8Box(*text);
      if (!box.ok())
        return absl::InvalidArgumentError(absl::StrCat(bbox, ": ", box.status().message()));
      scenes.push_back({name, image, *box});
    }
  }

  std::vector<DetectScene> list;
  std::string temp_dir;
  if (options.protocol == "mosaic") {
    const std::vector<std::string> negatives =
        SortedFiles((fs::path(options.data_dir) / "negative").string(), ".jpg");
    if (negatives.size() < 3) return absl::NotFoundError("mosaic protocol needs >= 3 negatives");
    std::string pattern = (fs::temp_directory_path() / "seekmap-ko8-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) return absl::InternalError("cannot create temp dir");
    temp_dir = pattern;
    std::mt19937_64 rng(options.seed);
    std::map<int, cv::Mat> negative_cache;
    for (size_t i = 0; i < scenes.size(); ++i) {
      Ko8Scene& s = scenes[i];
      cv::Mat scene = cv::imread(s.image, cv::IMREAD_COLOR);
      if (scene.empty()) return absl::DataLossError(absl::StrCat(s.image, ": cannot decode"));
      cv::Mat mosaic(2 * kQuadrantH, 2 * kQuadrantW, CV_8UC3);
      const int quadrant = static_cast<int>(rng() % 4);
      // Three distinct negatives.
      int picks[3];
      for (int k = 0; k < 3; ++k) {
        bool fresh = false;
        while (!fresh) {
          picks[k] = static_cast<int>(rng() % negatives.size());
          fresh = std::find(picks, picks + k, picks[k]) == picks + k;
        }
      }
      int next = 0;
      for (int q = 0; q < 4; ++q) {
        const cv::Rect rect((q % 2) * kQuadrantW, (q / 2) * kQuadrantH, kQuadrantW, kQuadrantH);
        cv::Mat tile;
        if (q == quadrant) {
          tile = scene;
        } else {
          auto it = negative_cache.find(picks[next]);
          if (it == negative_cache.end()) {
            cv::Mat neg = cv::imread(negatives[picks[next]], cv::IMREAD_COLOR);
            if (neg.empty()) return absl::DataLossError(negatives[picks[next]] + ": cannot decode");
            it = negative_cache.emplace(picks[next], neg).first;
          }
          tile = it->second;
          ++next;
        }
        if (tile.size() != rect.size()) {
          cv::resize(tile, mosaic(rect), rect.size(), 0, 0, cv::INTER_AREA);
        } else {
          tile.copyTo(mosaic(rect));
        }
      }
      // Scale the box if the scene is not 640x480 (KO8 scenes are).
      const double sx = static_cast<double>(kQuadrantW) / scene.cols;
      const double sy = static_cast<double>(kQuadrantH) / scene.rows;
      if (sx != 1.0 || sy != 1.0) {
        cv::Mat resized;
        cv::resize(scene, resized, cv::Size(kQuadrantW, kQuadrantH));
        resized.copyTo(mosaic(cv::Rect((quadrant % 2) * kQuadrantW, (quadrant / 2) * kQuadrantH,
                                       kQuadrantW, kQuadrantH)));
      }
      s.box = {s.box.cx * sx + (quadrant % 2) * kQuadrantW,
               s.box.cy * sy + (quadrant / 2) * kQuadrantH, s.box.w * sx, s.box.h * sy};
      const std::string path =
          (fs::path(temp_dir) / absl::StrFormat("mosaic_%04d_%s.png", i, s.object)).string();
      // PNG (level 1): lossless, so the mosaic holds the scene's own pixels.
      if (!cv::imwrite(path, mosaic, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
        return absl::DataLossError(absl::StrCat(path, ": cannot write"));
      }
      s.image = path;
      if (progress != nullptr && (i + 1) % 100 == 0) {
        std::fprintf(progress, "mosaics: %zu/%zu\n", i + 1, scenes.size());
      }
    }
  } else if (options.protocol != "plain") {
    return absl::InvalidArgumentError("protocol must be plain or mosaic");
  }
  for (const Ko8Scene& s : scenes) list.push_back({s.image, s.image, s.object});

  absl::StatusOr<std::vector<DetectResult>> results =
      RunDetection(objects, list, options.detect, progress);
  if (!temp_dir.empty()) {
    std::error_code ec;
    fs::remove_all(temp_dir, ec);
  }
  if (!results.ok()) return results.status();
  Ko8Report report;
  std::map<std::string, Ko8ObjectRate> rates;
  double seconds = 0;
  for (size_t i = 0; i < scenes.size(); ++i) {
    const DetectResult& r = (*results)[i];
    Ko8ObjectRate& rate = rates[scenes[i].object];
    rate.name = scenes[i].object;
    ++rate.scenes;
    const bool hit = scenes[i].box.Contains(r.x, r.y);
    rate.hits += hit;
    report.hits += hit;
    ++report.scenes;
    seconds += r.seconds;
  }
  for (const char* name : kObjects) report.objects.push_back(rates[name]);
  report.seconds_per_scene = report.scenes > 0 ? seconds / report.scenes : 0;
  if (results_out != nullptr) *results_out = *std::move(results);
  return report;
}

std::string Ko8Usage() {
  return "usage: seekmap-eval ko8 --data DIR [--protocol plain|mosaic] [--seed S]\n"
         "                        [--per-object N] [--out HYPS.csv] [detect options]\n"
         "\n"
         "Strongest-hypothesis detection rate on CMU KO8 single (datasets.md section 1):\n"
         "a hit = the hypothesis lies inside the scene's box (cx cy w h).\n"
         "  plain:  scenes and training images at --width (default 320, i.e. halved)\n"
         "  mosaic: each scene in a seeded random quadrant of a 1280x960 mosaic, the other\n"
         "          three random negatives (640x480); --width defaults to 640 (halved)\n"
         "  --data DIR        ko8_single directory (with single/ and negative/)\n"
         "  --seed S          mosaic layout seed (default 0); also the k-means seed\n"
         "  --per-object N    first N scenes of each object only (default all 100)\n"
         "  --out HYPS.csv    also write the hypotheses (detect's format)\n"
         "\n" +
         DetectOptionsUsage() +
         "\n"
         "Exit status: 0 evaluated; 1 missing data or detector error; 2 usage.\n";
}

int RunKo8Command(int argc, char** argv) {
  Ko8Options options;
  std::vector<std::string> given;
  std::string out_path;
  auto usage = [](const std::string& message) {
    std::fprintf(stderr, "seekmap-eval ko8: %s\n\n%s", message.c_str(), Ko8Usage().c_str());
    return kExitUsage;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    std::string error;
    if (arg == "--help" || arg == "-h") {
      std::fputs(Ko8Usage().c_str(), stdout);
      return kExitOk;
    } else if (arg == "--data" || arg == "--protocol" || arg == "--out") {
      if (i + 1 >= argc) return usage(std::string(arg) + " needs a value");
      (arg == "--data"       ? options.data_dir
       : arg == "--protocol" ? options.protocol
                             : out_path) = argv[++i];
    } else if (arg == "--per-object") {
      if (i + 1 >= argc) return usage("--per-object needs a number");
      options.max_scenes_per_object = std::atoi(argv[++i]);
      if (options.max_scenes_per_object < 1) return usage("--per-object needs a number >= 1");
    } else if (ParseDetectOption(argc, argv, &i, &options.detect, &given, &error)) {
      if (!error.empty()) return usage(error);
      if (given.back() == "--seed") options.seed = options.detect.seed;
    } else {
      return usage("unknown argument '" + std::string(arg) + "'");
    }
  }
  if (options.data_dir.empty()) return usage("--data is required");
  if (options.protocol != "plain" && options.protocol != "mosaic") {
    return usage("--protocol must be plain or mosaic");
  }
  if (options.protocol == "mosaic" &&
      std::find(given.begin(), given.end(), "--width") == given.end()) {
    options.detect.width = kQuadrantW;  // the 1280 px mosaic halved
  }
  if (absl::Status st = ApplyMethodDefaults(given, &options.detect); !st.ok()) {
    return usage(std::string(st.message()));
  }
  std::vector<DetectResult> results;
  absl::StatusOr<Ko8Report> report = RunKo8(options, stderr, &results);
  if (!report.ok()) {
    std::fprintf(stderr, "seekmap-eval ko8: %s\n", std::string(report.status().message()).c_str());
    return kExitFailure;
  }
  if (!out_path.empty()) {
    if (absl::Status st = WriteHypotheses(out_path, results); !st.ok()) {
      std::fprintf(stderr, "seekmap-eval ko8: %s\n", std::string(st.message()).c_str());
      return kExitFailure;
    }
  }
  const DetectConfig& c = options.detect;
  std::printf(
      "KO8 %s protocol%s, method %s, descriptors %s, similarity %s, width %d\n",
      options.protocol.c_str(),
      options.protocol == "mosaic" ? absl::StrFormat(" (seed %d)", options.seed).c_str() : "",
      c.method.c_str(), c.descriptors.c_str(), c.similarity.c_str(), c.width);
  std::printf("%-10s %6s %6s %8s\n", "object", "scenes", "hits", "rate %");
  for (const Ko8ObjectRate& r : report->objects) {
    std::printf("%-10s %6d %6d %8.1f\n", r.name.c_str(), r.scenes, r.hits,
                r.scenes > 0 ? 100.0 * r.hits / r.scenes : 0.0);
  }
  std::printf("%-10s %6d %6d %8.1f\n", "overall", report->scenes, report->hits,
              100.0 * report->Rate());
  std::printf("detection time: %.1f ms per scene\n", 1e3 * report->seconds_per_scene);
  return kExitOk;
}

}  // namespace seekmap::eval
