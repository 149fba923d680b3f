#include "tools/eval/detect_command.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string_view>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/vision/descriptors.h"
#include "core/vision/multi_set_detector.h"
#include "core/vision/rfch.h"
#include "core/vision/rfch_detector.h"
#include "core/vision/shape_score.h"
#include "opencv2/core.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "tools/eval/baselines.h"

namespace seekmap::eval {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

// One detection method at detection scale: objects and scenes are given
// already scaled; coordinates are pixels of the scene given.
class SceneDetector {
 public:
  virtual ~SceneDetector() = default;
  virtual absl::Status AddObject(const std::string& name, const cv::Mat& bgr,
                                 const cv::Mat& mask) = 0;
  // (x, y, score) of the strongest hypothesis.
  virtual absl::StatusOr<std::array<double, 3>> Strongest(const cv::Mat& scene_bgr,
                                                          const std::string& name) = 0;
};

// The stock OpenCV baselines (tools/eval/baselines.h) behind the same
// interface. A baseline that finds nothing (SIFT with no ratio-test match)
// answers (-1, -1) with score -inf: a miss, never a lucky guess.
class BaselineSceneDetector : public SceneDetector {
 public:
  explicit BaselineSceneDetector(std::unique_ptr<BaselineDetector> baseline)
      : baseline_(std::move(baseline)) {}
  absl::Status AddObject(const std::string& name, const cv::Mat& bgr,
                         const cv::Mat& mask) override {
    return baseline_->AddObject({name, bgr, mask});
  }
  absl::StatusOr<std::array<double, 3>> Strongest(const cv::Mat& scene,
                                                  const std::string& name) override {
    absl::StatusOr<BaselineHypothesis> h = baseline_->Strongest(scene, name);
    if (absl::IsNotFound(h.status())) {
      return std::array<double, 3>{-1.0, -1.0, -std::numeric_limits<double>::infinity()};
    }
    if (!h.ok()) return h.status();
    return std::array<double, 3>{h->x, h->y, h->score};
  }

 private:
  std::unique_ptr<BaselineDetector> baseline_;
};

absl::StatusOr<std::unique_ptr<SceneDetector>> MakeBaseline(const std::string& method) {
  absl::StatusOr<std::unique_ptr<BaselineDetector>> b = CreateBaselineDetector(method);
  if (!b.ok()) return b.status();
  return std::make_unique<BaselineSceneDetector>(*std::move(b));
}

// RFCH with one model per (training scale, descriptor set), combined by
// vision::MultiSetDetector: per scale the vote matrices of the descriptor
// sets are summed, each divided by its model's self vote (so that sets of
// different ranges weigh alike); the strongest window over all scales wins.
class RfchSceneDetector : public SceneDetector {
 public:
  RfchSceneDetector(const DetectConfig& config, std::vector<vision::DescriptorSet> descriptors,
                    vision::DetectorOptions options)
      : config_(config),
        descriptors_(std::move(descriptors)),
        detector_(options, vision::SetCombination::kSum) {}

  absl::Status AddObject(const std::string& name, const cv::Mat& bgr,
                         const cv::Mat& mask) override {
    vision::RfchOptions options;
    options.kmeans.num_clusters = config_.clusters;
    options.kmeans.alpha = config_.alpha;
    options.kmeans.seed = config_.seed;
    options.d_max_px = config_.d_max_px;
    options.black_background = config_.black_background;
    std::vector<std::vector<vision::ObjectModel>> groups;
    for (size_t s = 0; s < config_.train_scales.size(); ++s) {
      const double scale = config_.train_scales[s];
      cv::Mat image = bgr, m = mask;
      if (scale != 1.0) {
        cv::resize(bgr, image, cv::Size(), scale, scale,
                   scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
        cv::resize(mask, m, image.size(), 0, 0, cv::INTER_NEAREST);
      }
      groups.emplace_back();
      for (const vision::DescriptorSet& set : descriptors_) {
        absl::StatusOr<vision::ObjectModel> model = vision::TrainObjectModel(
            absl::StrCat(name, "@", s, "/", set.name), image, m, set, options);
        if (!model.ok()) return model.status();
        groups.back().push_back(*std::move(model));
      }
    }
    if (config_.shape_weight > 0) {
      absl::StatusOr<vision::ShapeModel> shape = vision::TrainShapeModel(bgr, mask, ShapeOpts());
      if (!shape.ok()) return shape.status();
      shapes_[name] = *std::move(shape);
    }
    return detector_.AddObject(name, std::move(groups));
  }

  absl::StatusOr<std::array<double, 3>> Strongest(const cv::Mat& scene,
                                                  const std::string& name) override {
    absl::StatusOr<std::vector<vision::MultiSetDetection>> d =
        detector_.Detect(scene, {name}, config_.threads);
    if (!d.ok()) return d.status();
    const vision::Hypothesis& h = (*d)[0].strongest;
    if (config_.shape_weight <= 0 || (*d)[0].votes.votes.empty() || h.score <= 0) {
      return std::array<double, 3>{h.x, h.y, h.score};
    }
    vision::ShapeRerankOptions rerank;
    rerank.weight = config_.shape_weight;
    rerank.candidates = config_.shape_candidates;
    const vision::RerankedHypothesis r = vision::RerankByShape(
        (*d)[0].votes, vision::ShapeScene(scene, ShapeOpts()), shapes_.at(name), rerank);
    return std::array<double, 3>{r.window.x, r.window.y, r.combined};
  }

 private:
  vision::ShapeOptions ShapeOpts() const {
    vision::ShapeOptions o;
    o.spread_px = config_.shape_spread_px;
    return o;
  }
  DetectConfig config_;
  std::vector<vision::DescriptorSet> descriptors_;
  vision::MultiSetDetector detector_;
  std::map<std::string, vision::ShapeModel> shapes_;
};

absl::StatusOr<std::unique_ptr<SceneDetector>> MakeDetector(const DetectConfig& config) {
  if (config.method != "rfch" && config.method != "rfch+" && config.method != "colorhist") {
    return MakeBaseline(config.method);
  }
  // "a+b": one model per set, votes combined (RfchSceneDetector).
  std::vector<vision::DescriptorSet> sets;
  for (const absl::string_view name : absl::StrSplit(config.descriptors, '+')) {
    absl::StatusOr<vision::DescriptorSet> set = vision::ParseDescriptorSet(std::string(name));
    if (!set.ok()) return set.status();
    sets.push_back(*std::move(set));
  }
  vision::DetectorOptions options;
  options.window_px = config.window_px;
  options.step_px = config.step_px;
  options.similarity = config.similarity == "chi2" ? vision::Similarity::kChiSquare
                                                   : vision::Similarity::kIntersection;
  options.window_object_fraction = config.window_object_fraction;
  options.window_object_shape = config.window_object_shape;
  options.scene_ratio = static_cast<vision::SceneWeighting>(config.scene_ratio);
  std::string error;
  if (!options.IsValid(&error)) return absl::InvalidArgumentError(error);
  return std::make_unique<RfchSceneDetector>(config, std::move(sets), options);
}

absl::StatusOr<cv::Mat> ReadImage(const std::string& path, int flags, const char* what) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return absl::NotFoundError(absl::StrFormat("%s %s: no such file", what, path));
  }
  cv::Mat image;
  try {
    image = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    return absl::DataLossError(absl::StrFormat("%s %s: cannot decode: %s", what, path, e.what()));
  }
  if (image.empty())
    return absl::DataLossError(absl::StrFormat("%s %s: cannot decode", what, path));
  return image;
}

// Rows of a CSV with the given header; fields trimmed; empty lines skipped.
absl::StatusOr<std::vector<std::vector<std::string>>> ReadCsv(
    const std::string& path, const std::vector<std::string>& header) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  std::vector<std::vector<std::string>> rows;
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<std::string> fields = absl::StrSplit(line, ',');
    for (std::string& f : fields) {
      const size_t b = f.find_first_not_of(" \t"), e = f.find_last_not_of(" \t");
      f = b == std::string::npos ? "" : f.substr(b, e - b + 1);
    }
    if (!header_seen) {
      if (fields != header) {
        return absl::InvalidArgumentError(absl::StrCat(path, ":", line_no, ": header must be '",
                                                       absl::StrJoin(header, ","), "'"));
      }
      header_seen = true;
      continue;
    }
    if (fields.size() != header.size()) {
      return absl::InvalidArgumentError(absl::StrCat(path, ":", line_no, ": ", fields.size(),
                                                     " fields, expected ", header.size()));
    }
    for (const std::string& f : fields) {
      if (f.empty())
        return absl::InvalidArgumentError(absl::StrCat(path, ":", line_no, ": empty field"));
    }
    rows.push_back(std::move(fields));
  }
  if (!header_seen) return absl::InvalidArgumentError(absl::StrCat(path, ": empty file"));
  return rows;
}

std::string Resolve(const std::string& csv, const std::string& p) {
  const std::filesystem::path path(p);
  if (path.is_absolute()) return p;
  return (std::filesystem::path(csv).parent_path() / path).string();
}

bool ParseInt(const std::string& text, int* out) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), *out);
  return ec == std::errc() && ptr == text.data() + text.size();
}

bool ParseDouble(const std::string& text, double* out) {
  char* end = nullptr;
  *out = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && std::isfinite(*out);
}

}  // namespace

absl::Status ApplyMethodDefaults(const std::vector<std::string>& given, DetectConfig* c) {
  auto set = [&](const char* option) {
    return std::find(given.begin(), given.end(), option) != given.end();
  };
  if (c->method == "colorhist") {
    // The seed's colour histogram: labels of [R,G] clusters, no pairs.
    if (!set("--descriptors")) c->descriptors = "colorhist";
    if (!set("--dmax")) c->d_max_px = 0;
  } else if (c->method == "rfch+") {
    // Our extensions beyond the seed (docs/vision-eval.md measures them).
    if (!set("--descriptors")) c->descriptors = "6d+9d";
    if (!set("--window-fraction")) c->window_object_fraction = 0.5;
    if (!set("--alpha")) c->alpha = 2.0;
    if (!set("--scene-ratio")) c->scene_ratio = 2;
    if (!set("--photo-descriptors")) c->black_background = false;
    if (!set("--shape-weight")) c->shape_weight = 3.0;
  } else if (c->descriptors.empty()) {
    c->descriptors = "6d";
  }
  if (c->similarity != "intersection" && c->similarity != "chi2") {
    return absl::InvalidArgumentError("--similarity must be intersection or chi2");
  }
  return absl::OkStatus();
}

std::string DetectOptionsUsage() {
  return "  --width W          scenes scaled to width W, training images by the same factor\n"
         "                     (default 320, the protocol for 640x480 scenes)\n"
         "  --method M         rfch (default; the seed's RFCH), rfch+ (our extensions:\n"
         "                     6d+9d sets combined, window = half the object's shorter\n"
         "                     side, cluster radius alpha 2, scene contrast weights\n"
         "                     (--scene-ratio 2), model\n"
         "                     descriptors on the photo, edge-shape re-ranking\n"
         "                     --shape-weight 3), colorhist (label histogram of [R,G] "
         "clusters,\n"
         "                     d_max 0), backproject | sift | template (baselines)\n"
         "  --descriptors D    colorhist 2d 4d 5d-grad 5d-lap 6d 10d 5d-i 9d (default 6d), or\n"
         "                     a+b: one model per set, votes / self vote summed\n"
         "  --similarity S     intersection (default) | chi2\n"
         "  --clusters N       k-means clusters per object (default 80)\n"
         "  --alpha A          cluster radius = A x mean member distance (default 1.5)\n"
         "  --dmax D           pixel-pair distance, px at detection scale (default 10)\n"
         "  --window W --step S  sliding window and step, px (default 40, 20)\n"
         "  --window-fraction F  window = F x the object's smaller side (0 = fixed)\n"
         "  --window-shape 0|1 with --window-fraction: F x the object's box (w x h)\n"
         "  --scene-ratio 0|1|2  bin weights from the scene's histogram: 0 none, 1\n"
         "                     min(1, h_model / h_scene), 2 max(0, 1 - h_scene / h_model)\n"
         "  --photo-descriptors 0|1  model descriptors on the photo, not the masked image\n"
         "  --train-scales a,b,..  one model per training-image scale (default 1)\n"
         "  --threads T        threads over models (default 1)\n"
         "  --shape-weight W   re-rank the vote maxima by vote / best + W x edge-shape\n"
         "                     score (0 = off, the default but for rfch+: 3)\n"
         "  --shape-candidates K  vote maxima re-ranked (default 32)\n"
         "  --shape-spread P   scene edge orientations spread over +-P px (default 1)\n"
         "  --seed S           k-means seed (default 0)\n";
}

bool ParseDetectOption(int argc, char** argv, int* i, DetectConfig* c,
                       std::vector<std::string>* given, std::string* error) {
  const std::string arg = argv[*i];
  static const char* kOptions[] = {"--width",
                                   "--method",
                                   "--descriptors",
                                   "--similarity",
                                   "--clusters",
                                   "--alpha",
                                   "--dmax",
                                   "--window",
                                   "--step",
                                   "--window-fraction",
                                   "--window-shape",
                                   "--scene-ratio",
                                   "--photo-descriptors",
                                   "--train-scales",
                                   "--threads",
                                   "--seed",
                                   "--shape-weight",
                                   "--shape-candidates",
                                   "--shape-spread"};
  if (std::find(std::begin(kOptions), std::end(kOptions), arg) == std::end(kOptions)) return false;
  if (*i + 1 >= argc) {
    *error = arg + " needs a value";
    return true;
  }
  const std::string v = argv[++*i];
  given->push_back(arg);
  int n = 0;
  double d = 0;
  auto need_int = [&](int lo, int* out) {
    if (!ParseInt(v, &n) || n < lo) {
      *error = absl::StrCat(arg, " needs an integer >= ", lo);
    } else {
      *out = n;
    }
  };
  if (arg == "--width") {
    need_int(16, &c->width);
  } else if (arg == "--method") {
    c->method = v;
  } else if (arg == "--descriptors") {
    c->descriptors = v;
  } else if (arg == "--similarity") {
    c->similarity = v;
  } else if (arg == "--clusters") {
    need_int(1, &c->clusters);
  } else if (arg == "--alpha") {
    if (!ParseDouble(v, &d) || d <= 0) *error = "--alpha needs a number > 0";
    c->alpha = d;
  } else if (arg == "--dmax") {
    need_int(0, &c->d_max_px);
  } else if (arg == "--window") {
    need_int(2, &c->window_px);
  } else if (arg == "--step") {
    need_int(1, &c->step_px);
  } else if (arg == "--window-fraction") {
    if (!ParseDouble(v, &d) || d < 0) *error = "--window-fraction needs a number >= 0";
    c->window_object_fraction = d;
  } else if (arg == "--scene-ratio") {
    if (v != "0" && v != "1" && v != "2") *error = "--scene-ratio needs 0, 1 or 2";
    c->scene_ratio = v[0] - '0';
  } else if (arg == "--window-shape") {
    if (v != "0" && v != "1") *error = "--window-shape needs 0 or 1";
    c->window_object_shape = v == "1";
  } else if (arg == "--photo-descriptors") {
    if (v != "0" && v != "1") *error = arg + " needs 0 or 1";
    c->black_background = v != "1";
  } else if (arg == "--train-scales") {
    c->train_scales.clear();
    for (const absl::string_view s : absl::StrSplit(v, ',')) {
      if (!ParseDouble(std::string(s), &d) || d <= 0) {
        *error = "--train-scales needs positive numbers a,b,...";
        break;
      }
      c->train_scales.push_back(d);
    }
  } else if (arg == "--threads") {
    need_int(1, &c->threads);
  } else if (arg == "--shape-weight") {
    if (!ParseDouble(v, &d) || d < 0) *error = "--shape-weight needs a number >= 0";
    c->shape_weight = d;
  } else if (arg == "--shape-candidates") {
    need_int(1, &c->shape_candidates);
  } else if (arg == "--shape-spread") {
    need_int(0, &c->shape_spread_px);

  } else if (arg == "--seed") {
    need_int(0, &n);
    c->seed = static_cast<uint64_t>(n);
  }
  return true;
}

absl::StatusOr<std::vector<DetectObject>> ReadObjectsCsv(const std::string& path) {
  absl::StatusOr<std::vector<std::vector<std::string>>> rows =
      ReadCsv(path, {"name", "image", "mask"});
  if (!rows.ok()) return rows.status();
  std::vector<DetectObject> out;
  for (const auto& r : *rows) out.push_back({r[0], Resolve(path, r[1]), Resolve(path, r[2])});
  return out;
}

absl::StatusOr<std::vector<DetectScene>> ReadScenesCsv(const std::string& path) {
  absl::StatusOr<std::vector<std::vector<std::string>>> rows = ReadCsv(path, {"image", "object"});
  if (!rows.ok()) return rows.status();
  std::vector<DetectScene> out;
  for (const auto& r : *rows) out.push_back({r[0], Resolve(path, r[0]), r[1]});
  return out;
}

absl::StatusOr<std::vector<DetectResult>> RunDetection(const std::vector<DetectObject>& objects,
                                                       const std::vector<DetectScene>& scenes,
                                                       const DetectConfig& config,
                                                       std::FILE* progress) {
  std::map<std::string, const DetectObject*> by_name;
  for (const DetectObject& o : objects) {
    if (!by_name.emplace(o.name, &o).second) {
      return absl::InvalidArgumentError(absl::StrCat("object '", o.name, "' listed twice"));
    }
  }
  for (const DetectScene& s : scenes) {
    if (by_name.count(s.object) == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("scene ", s.image, ": object '", s.object, "' is not in the objects list"));
    }
  }
  // One detector per scale factor (scenes of different sizes), objects
  // trained on first use.
  std::map<double, std::unique_ptr<SceneDetector>> detectors;
  std::map<double, std::map<std::string, bool>> trained;
  std::vector<DetectResult> results;
  for (size_t i = 0; i < scenes.size(); ++i) {
    const DetectScene& s = scenes[i];
    absl::StatusOr<cv::Mat> scene = ReadImage(s.path, cv::IMREAD_COLOR, "scene");
    if (!scene.ok()) return scene.status();
    const double factor = static_cast<double>(config.width) / scene->cols;
    auto& detector = detectors[factor];
    if (detector == nullptr) {
      absl::StatusOr<std::unique_ptr<SceneDetector>> d = MakeDetector(config);
      if (!d.ok()) return d.status();
      detector = *std::move(d);
    }
    if (!trained[factor][s.object]) {
      const DetectObject& o = *by_name[s.object];
      absl::StatusOr<cv::Mat> image = ReadImage(o.image, cv::IMREAD_COLOR, "object image");
      if (!image.ok()) return image.status();
      absl::StatusOr<cv::Mat> mask = ReadImage(o.mask, cv::IMREAD_GRAYSCALE, "object mask");
      if (!mask.ok()) return mask.status();
      if (mask->size() != image->size()) {
        return absl::InvalidArgumentError(
            absl::StrCat("object '", o.name, "': mask and image differ in size"));
      }
      cv::Mat small_image, small_mask;
      cv::resize(*image, small_image, cv::Size(), factor, factor,
                 factor < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
      cv::resize(*mask, small_mask, small_image.size(), 0, 0, cv::INTER_NEAREST);
      if (absl::Status st = detector->AddObject(o.name, small_image, small_mask); !st.ok()) {
        return st;
      }
      trained[factor][s.object] = true;
    }
    const auto start = std::chrono::steady_clock::now();
    cv::Mat small;
    cv::resize(*scene, small,
               cv::Size(config.width, static_cast<int>(std::lround(scene->rows * factor))), 0, 0,
               factor < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    absl::StatusOr<std::array<double, 3>> h = detector->Strongest(small, s.object);
    if (!h.ok()) return h.status();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // Centre of a scaled pixel back to the original image.
    results.push_back({s.image, s.object, (*h)[0] / factor, (*h)[1] / factor, (*h)[2], seconds});
    if (progress != nullptr) {
      std::fprintf(progress, "[%zu/%zu] %s %s: (%.1f, %.1f) score %.4f, %.1f ms\n", i + 1,
                   scenes.size(), s.image.c_str(), s.object.c_str(), results.back().x,
                   results.back().y, (*h)[2], 1e3 * seconds);
    }
  }
  return results;
}

absl::Status WriteHypotheses(const std::string& path, const std::vector<DetectResult>& results) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) return absl::PermissionDeniedError(absl::StrCat(tmp, ": cannot write"));
    out << "image,object,x,y,score\n";
    for (const DetectResult& r : results) {
      out << absl::StrFormat("%s,%s,%.2f,%.2f,%.6f\n", r.image, r.object, r.x, r.y, r.score);
    }
    if (!out.flush()) return absl::DataLossError(absl::StrCat(tmp, ": write failed"));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return absl::DataLossError(absl::StrCat(path, ": rename failed: ", ec.message()));
  return absl::OkStatus();
}

std::string DetectUsage() {
  return "usage: seekmap-eval detect --objects OBJECTS.csv --scenes SCENES.csv --out HYPS.csv\n"
         "                           [--width 320] [--descriptors NAME]\n"
         "                           [--similarity intersection|chi2]\n"
         "                           [--method rfch|rfch+|colorhist|backproject|sift|template]\n"
         "\n"
         "Strongest hypothesis of the scene's object in every scene. OBJECTS.csv: header\n"
         "name,image,mask; SCENES.csv: header image,object (paths absolute or relative to\n"
         "the CSV). HYPS.csv: image,object,x,y,score, x,y in pixels of the original scene.\n"
         "Progress on stderr (one line per scene with its time).\n"
         "\n" +
         DetectOptionsUsage() +
         "\n"
         "Exit status: 0 written; 1 unreadable list/image or detector error; 2 usage.\n";
}

int RunDetect(int argc, char** argv) {
  std::string objects_path, scenes_path, out_path;
  DetectConfig config;
  std::vector<std::string> given;
  auto usage = [](const std::string& message) {
    std::fprintf(stderr, "seekmap-eval detect: %s\n\n%s", message.c_str(), DetectUsage().c_str());
    return kExitUsage;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    std::string error;
    if (arg == "--help" || arg == "-h") {
      std::fputs(DetectUsage().c_str(), stdout);
      return kExitOk;
    } else if (arg == "--objects" || arg == "--scenes" || arg == "--out") {
      if (i + 1 >= argc) return usage(std::string(arg) + " needs a file");
      (arg == "--objects" ? objects_path : arg == "--scenes" ? scenes_path : out_path) = argv[++i];
    } else if (ParseDetectOption(argc, argv, &i, &config, &given, &error)) {
      if (!error.empty()) return usage(error);
    } else {
      return usage("unknown argument '" + std::string(arg) + "'");
    }
  }
  if (objects_path.empty() || scenes_path.empty() || out_path.empty()) {
    return usage("--objects, --scenes and --out are required");
  }
  if (absl::Status st = ApplyMethodDefaults(given, &config); !st.ok()) {
    return usage(std::string(st.message()));
  }
  auto fail = [](const absl::Status& st) {
    std::fprintf(stderr, "seekmap-eval detect: %s\n", std::string(st.message()).c_str());
    return kExitFailure;
  };
  absl::StatusOr<std::vector<DetectObject>> objects = ReadObjectsCsv(objects_path);
  if (!objects.ok()) return fail(objects.status());
  absl::StatusOr<std::vector<DetectScene>> scenes = ReadScenesCsv(scenes_path);
  if (!scenes.ok()) return fail(scenes.status());
  absl::StatusOr<std::vector<DetectResult>> results =
      RunDetection(*objects, *scenes, config, stderr);
  if (!results.ok()) return fail(results.status());
  if (absl::Status st = WriteHypotheses(out_path, *results); !st.ok()) return fail(st);
  double total = 0;
  for (const DetectResult& r : *results) total += r.seconds;
  std::printf("%zu scenes, method %s, descriptors %s: %.1f ms per scene (detection)\n",
              results->size(), config.method.c_str(), config.descriptors.c_str(),
              results->empty() ? 0.0 : 1e3 * total / results->size());
  std::printf("wrote %s\n", out_path.c_str());
  return kExitOk;
}

}  // namespace seekmap::eval
