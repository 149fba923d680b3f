#include "daemon/runtime/object_pipeline.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/vision/descriptors.h"
#include "core/vision/multi_set_detector.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace seekmap::runtime {
namespace {

constexpr int kMinWidth = 64;
constexpr int kMinHeight = 48;
constexpr int kMaxSide = 4096;

absl::Status Invalid(const std::string& field, const std::string& what) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", what));
}

absl::StatusOr<cv::Mat> DecodeChecked(const std::string& bytes, const std::string& field,
                                      int flags) {
  if (bytes.empty()) return Invalid(field, "is empty (expected PNG or JPEG bytes)");
  const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1,
                    const_cast<char*>(bytes.data()));  // imdecode only reads
  cv::Mat image;
  try {
    image = cv::imdecode(raw, flags);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty()) {
    return Invalid(field, absl::StrCat("cannot decode ", bytes.size(),
                                       " bytes as an image (expected PNG or JPEG)"));
  }
  if (image.cols < kMinWidth || image.rows < kMinHeight) {
    return Invalid(field, absl::StrCat("image is ", image.cols, " x ", image.rows, "; at least ",
                                       kMinWidth, " x ", kMinHeight, " needed"));
  }
  if (image.cols > kMaxSide || image.rows > kMaxSide) {
    return Invalid(field, absl::StrCat("image is ", image.cols, " x ", image.rows, "; at most ",
                                       kMaxSide, " per side"));
  }
  return image;
}

std::string EncodePng(const cv::Mat& image) {
  std::vector<uint8_t> out;
  cv::imencode(".png", image, out);
  return std::string(out.begin(), out.end());
}

double DetectionScale(int image_width, int detection_width) {
  return std::min(1.0, static_cast<double>(detection_width) / image_width);
}

cv::Mat Resized(const cv::Mat& image, double scale, int interpolation) {
  if (scale == 1.0) return image;
  cv::Mat out;
  cv::resize(image, out, cv::Size(), scale, scale, interpolation);
  return out;
}

cv::Mat Thumbnail(const vision::TeachingResult& seg, int max_side) {
  const cv::Mat crop = seg.masked_image(seg.bounding_box);
  const double scale =
      std::min(1.0, static_cast<double>(max_side) / std::max(crop.cols, crop.rows));
  return Resized(crop, scale, cv::INTER_AREA).clone();
}

cv::Mat VotesImage(const vision::VoteMatrix& v) {
  cv::Mat out(std::max(v.rows, 1), std::max(v.cols, 1), CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < v.rows; ++r) {
    for (int c = 0; c < v.cols; ++c) {
      const double s = std::clamp(static_cast<double>(v.At(r, c)), 0.0, 1.0);
      out.at<uint8_t>(r, c) = static_cast<uint8_t>(std::lround(s * 255.0));
    }
  }
  return out;
}

}  // namespace

absl::Status ObjectPipelineOptions::Validate() const {
  const auto nested = [](const char* prefix, bool ok, const std::string& error) {
    return ok ? absl::OkStatus() : absl::InvalidArgumentError(absl::StrCat(prefix, error));
  };
  std::string error;
  if (detection_width_px < 32 || detection_width_px > 4096) {
    return absl::InvalidArgumentError(
        absl::StrCat("detection_width_px: must be in 32..4096, got ", detection_width_px));
  }
  const std::vector<std::string> set_names = absl::StrSplit(descriptors, '+');
  for (const std::string& set_name : set_names) {
    if (absl::StatusOr<vision::DescriptorSet> set = vision::ParseDescriptorSet(set_name);
        !set.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("descriptors: ", std::string(set.status().message())));
    }
  }
  if (absl::Status s = nested("rfch.", rfch.IsValid(&error), error); !s.ok()) return s;
  if (absl::Status s = nested("detector.", detector.IsValid(&error), error); !s.ok()) return s;
  if (train_scales.empty()) return absl::InvalidArgumentError("train_scales: must not be empty");
  for (double scale : train_scales) {
    if (!(scale >= 0.1 && scale <= 10.0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("train_scales: each must be in 0.1..10, got ", scale));
    }
  }
  // Their messages name "teaching.<field>", "sift.<field>".
  if (absl::Status s = teaching.Validate(); !s.ok()) return s;
  if (absl::Status s = sift.Validate(); !s.ok()) {
    std::string message(s.message());  // "sift_verifier.<field> ..."
    if (message.rfind("sift_verifier.", 0) == 0) message = "sift." + message.substr(14);
    return absl::InvalidArgumentError(message);
  }
  if (!(rerank.weight >= 0.0 && std::isfinite(rerank.weight))) {
    return absl::InvalidArgumentError("rerank.weight: must be finite and >= 0");
  }
  if (rerank.candidates < 1) return absl::InvalidArgumentError("rerank.candidates: must be >= 1");
  if (thumbnail_px < 16 || thumbnail_px > 1024) {
    return absl::InvalidArgumentError(
        absl::StrCat("thumbnail_px: must be in 16..1024, got ", thumbnail_px));
  }
  if (detect_threads < 1 || detect_threads > 64) {
    return absl::InvalidArgumentError(
        absl::StrCat("detect_threads: must be in 1..64, got ", detect_threads));
  }
  return absl::OkStatus();
}

ObjectPipelineOptions ObjectPipelineOptions::Seed() {
  ObjectPipelineOptions o;
  o.descriptors = "6d";
  o.rfch = vision::RfchOptions();
  o.detector = vision::DetectorOptions();
  o.shape_rerank = false;
  return o;
}

absl::StatusOr<cv::Mat> DecodeImage(const std::string& bytes, const std::string& field) {
  return DecodeChecked(bytes, field, cv::IMREAD_COLOR);
}

absl::StatusOr<cv::Mat> DecodeMask(const std::string& bytes, const std::string& field) {
  absl::StatusOr<cv::Mat> raw = DecodeChecked(bytes, field, cv::IMREAD_GRAYSCALE);
  if (!raw.ok()) return raw.status();
  cv::Mat mask;
  cv::threshold(*raw, mask, 0, 255, cv::THRESH_BINARY);
  return mask;
}

absl::StatusOr<TaughtObject> TeachObject(const std::string& name, const std::string& object_image,
                                         const std::string& background_image,
                                         const std::string& mask_png, bool dry_run,
                                         const ObjectPipelineOptions& options) {
  if (object_image.empty()) return Invalid("object_image", "is required");
  if (background_image.empty() == mask_png.empty()) {
    return Invalid("background_image, mask_png", "set exactly one of them");
  }
  absl::StatusOr<cv::Mat> image = DecodeImage(object_image, "object_image");
  if (!image.ok()) return image.status();
  absl::StatusOr<vision::TeachingResult> seg;
  if (!background_image.empty()) {
    absl::StatusOr<cv::Mat> background = DecodeImage(background_image, "background_image");
    if (!background.ok()) return background.status();
    if (background->size() != image->size()) {
      return Invalid(
          "background_image",
          absl::StrCat("is ", background->cols, " x ", background->rows, " but object_image is ",
                       image->cols, " x ", image->rows, " (both must show the same view)"));
    }
    seg = vision::TeachFromPair(*background, *image, options.teaching);
    if (!seg.ok()) {
      return Invalid("background_image, object_image", std::string(seg.status().message()));
    }
  } else {
    absl::StatusOr<cv::Mat> mask = DecodeMask(mask_png, "mask_png");
    if (!mask.ok()) return mask.status();
    if (mask->size() != image->size()) {
      return Invalid("mask_png",
                     absl::StrCat("is ", mask->cols, " x ", mask->rows, " but object_image is ",
                                  image->cols, " x ", image->rows));
    }
    seg = vision::TeachFromMask(*image, *mask, options.teaching);
    if (!seg.ok()) return Invalid("mask_png", std::string(seg.status().message()));
  }

  TaughtObject taught;
  taught.segmentation = *std::move(seg);
  taught.mask_png = EncodePng(taught.segmentation.mask);
  taught.thumbnail_png = EncodePng(Thumbnail(taught.segmentation, options.thumbnail_px));
  if (dry_run) return taught;

  std::vector<vision::DescriptorSet> sets;
  const std::vector<std::string> set_names = absl::StrSplit(options.descriptors, '+');
  for (const std::string& set_name : set_names) {
    absl::StatusOr<vision::DescriptorSet> set = vision::ParseDescriptorSet(set_name);
    if (!set.ok()) return set.status();
    sets.push_back(*std::move(set));
  }
  ObjectModelData& model = taught.model.emplace();
  model.detection_width_px = options.detection_width_px;
  model.taught_width = image->cols;
  model.taught_height = image->rows;
  const double base = DetectionScale(image->cols, options.detection_width_px);
  for (double train_scale : options.train_scales) {
    const double scale = base * train_scale;
    const cv::Mat bgr = Resized(*image, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    const cv::Mat mask = Resized(taught.segmentation.mask, scale, cv::INTER_NEAREST);
    for (const vision::DescriptorSet& set : sets) {
      absl::StatusOr<vision::ObjectModel> trained =
          vision::TrainObjectModel(name, bgr, mask, set, options.rfch);
      if (!trained.ok()) {
        return Invalid("object_image", absl::StrCat("cannot train a model at scale ", scale, ": ",
                                                    std::string(trained.status().message())));
      }
      taught.clusters = trained->clusters.size();
      model.rfch.push_back({train_scale, *std::move(trained)});
    }
  }
  {
    // The shape at detection scale (training scale 1), as RFCH sees it.
    const cv::Mat bgr = Resized(*image, base, base < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    const cv::Mat mask = Resized(taught.segmentation.mask, base, cv::INTER_NEAREST);
    absl::StatusOr<vision::ShapeModel> shape = vision::TrainShapeModel(bgr, mask);
    if (shape.ok()) model.shape = *std::move(shape);
    // else: too few edges; its hypotheses are not re-ranked.
  }
  // SIFT at the taught resolution: verification runs on full-resolution views.
  absl::StatusOr<vision::SiftModel> sift = vision::BuildSiftModel(*image, taught.segmentation.mask);
  if (sift.ok()) {
    taught.sift_keypoints = static_cast<int>(sift->keypoints.size());
    model.sift = *std::move(sift);
  }  // else: an untextured object; it is found by RFCH only.
  return taught;
}

LoadedObject LoadObject(uint64_t object_id, const std::string& name, ObjectModelData model) {
  LoadedObject out;
  out.object_id = object_id;
  out.name = name;
  out.detection_width_px = model.detection_width_px;
  std::map<double, size_t> group_of_scale;
  for (ObjectModelData::Rfch& m : model.rfch) {
    m.model.name = name;
    auto [it, added] = group_of_scale.emplace(m.train_scale, out.rfch.size());
    if (added) out.rfch.emplace_back();
    out.rfch[it->second].push_back(std::move(m.model));
  }
  out.shape = std::move(model.shape);
  out.sift = std::move(model.sift);
  return out;
}

namespace {

// DetectObjects and DetectCandidates: hypotheses above each object's
// threshold, or (candidates) the strongest maxima whatever their score, at
// least a window apart.
absl::StatusOr<std::vector<ObjectDetectionResult>> Detect(const cv::Mat& image,
                                                          const std::vector<LoadedObject>& objects,
                                                          bool verify, size_t max_hypotheses,
                                                          bool vote_matrix, bool candidates,
                                                          const ObjectPipelineOptions& options) {
  // Objects trained for the same detection width share one scaled scene and
  // one detector (descriptor images computed once per descriptor set).
  std::map<int, std::vector<const LoadedObject*>> by_width;
  for (const LoadedObject& o : objects) by_width[o.detection_width_px].push_back(&o);
  std::vector<ObjectDetectionResult> results;
  for (const auto& [width, group] : by_width) {
    const double scale = DetectionScale(image.cols, width);
    const cv::Mat scene = Resized(image, scale, cv::INTER_AREA);
    // Per object the mean of its set models' votes, each divided by its
    // self vote, best training-scale group (vision::MultiSetDetector).
    vision::MultiSetDetector detector(options.detector, vision::SetCombination::kMean);
    std::vector<std::string> ids;
    for (const LoadedObject* o : group) {
      ids.push_back(absl::StrCat(o->object_id));
      if (absl::Status st = detector.AddObject(ids.back(), o->rfch); !st.ok()) return st;
    }
    absl::StatusOr<std::vector<vision::MultiSetDetection>> found =
        detector.Detect(scene, ids, options.detect_threads);
    if (!found.ok()) return found.status();
    // Edge orientations of the scene, once for all objects re-ranked.
    std::optional<vision::ShapeScene> shape_scene;
    for (size_t i = 0; i < group.size(); ++i) {
      const LoadedObject* o = group[i];
      ObjectDetectionResult r;
      r.object_id = o->object_id;
      r.name = o->name;
      const vision::VoteMatrix& best_votes = (*found)[i].votes;
      const vision::Hypothesis& best = (*found)[i].strongest;
      const double best_threshold = (*found)[i].threshold;
      const auto back = [scale](vision::Hypothesis h) {
        h.x /= scale;
        h.y /= scale;
        return h;
      };
      r.strongest = back(best);
      if (options.shape_rerank && o->shape && !best_votes.votes.empty() && best.score > 0) {
        if (!shape_scene) shape_scene.emplace(scene);
        r.strongest =
            back(vision::RerankByShape(best_votes, *shape_scene, *o->shape, options.rerank).window);
      }
      const double threshold =
          candidates ? -std::numeric_limits<double>::infinity() : best_threshold;
      for (const vision::Hypothesis& h : vision::Hypotheses(best_votes, threshold)) {
        if (r.hypotheses.size() >= max_hypotheses) break;
        const vision::Hypothesis scaled = back(h);
        bool apart = true;
        if (candidates) {
          const double window = best_votes.window_px / scale;
          for (const vision::Hypothesis& kept : r.hypotheses) {
            apart = apart && std::hypot(kept.x - scaled.x, kept.y - scaled.y) >= window;
          }
        }
        if (apart) r.hypotheses.push_back(scaled);
      }
      r.threshold = best_threshold;
      if (vote_matrix) r.vote_matrix_png = EncodePng(VotesImage(best_votes));
      if (verify && o->sift) {
        const int side = static_cast<int>(std::lround(2.0 * best_votes.window_px / scale));
        const cv::Rect region(static_cast<int>(std::lround(r.strongest.x)) - side / 2,
                              static_cast<int>(std::lround(r.strongest.y)) - side / 2, side, side);
        absl::StatusOr<vision::SiftVerification> v = vision::VerifySift(
            *o->sift, image, region & cv::Rect(0, 0, image.cols, image.rows), options.sift);
        if (v.ok()) {
          r.verified = v->recognised;
          r.sift_matches = v->matches;
          if (v->recognised) {
            r.verified_x = v->x;
            r.verified_y = v->y;
          }
        }
      }
      results.push_back(std::move(r));
    }
  }
  std::sort(results.begin(), results.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  return results;
}

}  // namespace

absl::StatusOr<std::vector<ObjectDetectionResult>> DetectObjects(
    const cv::Mat& image, const std::vector<LoadedObject>& objects, bool verify,
    size_t max_hypotheses, bool vote_matrix, const ObjectPipelineOptions& options) {
  return Detect(image, objects, verify, max_hypotheses, vote_matrix, false, options);
}

absl::StatusOr<std::vector<ObjectDetectionResult>> DetectCandidates(
    const cv::Mat& image, const std::vector<LoadedObject>& objects, size_t count,
    const ObjectPipelineOptions& options) {
  return Detect(image, objects, false, count, false, true, options);
}

absl::Status CandidateCheckOptions::Validate() const {
  if (scales.empty()) return absl::InvalidArgumentError("scales: must not be empty");
  for (double s : scales) {
    if (!(s >= 0.25 && s <= 4.0)) {
      return absl::InvalidArgumentError(absl::StrCat("scales: each must be in 0.25..4, got ", s));
    }
  }
  for (const auto& [value, field] :
       {std::pair{shape_weight, "shape_weight"}, {score, "score"}, {sift_score, "sift_score"}}) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      return absl::InvalidArgumentError(absl::StrCat(field, ": must be finite and >= 0"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<CandidateCheck> CheckCandidate(const cv::Mat& view, const LoadedObject& object,
                                              const CandidateCheckOptions& check,
                                              const ObjectPipelineOptions& options) {
  if (view.empty()) return absl::InvalidArgumentError("view: empty image");
  CandidateCheck out;
  // Edge orientations at the model's own width, where its shape was taught.
  const double base = DetectionScale(view.cols, object.detection_width_px);
  std::optional<vision::ShapeScene> shape_scene;
  if (object.shape) shape_scene.emplace(Resized(view, base, cv::INTER_AREA));
  double best = -std::numeric_limits<double>::infinity();
  double total = 0.0;
  for (double scale : check.scales) {
    LoadedObject scaled = object;
    scaled.detection_width_px =
        std::max(32, static_cast<int>(std::lround(object.detection_width_px * scale)));
    absl::StatusOr<std::vector<ObjectDetectionResult>> found =
        DetectObjects(view, {scaled}, true, 1, false, options);
    if (!found.ok()) return found.status();
    if (found->empty()) continue;
    const ObjectDetectionResult& r = found->front();
    const double shape =
        shape_scene ? shape_scene->Score(*object.shape, r.strongest.x * base, r.strongest.y * base)
                    : 0.0;
    const double score = r.strongest.score + check.shape_weight * shape;
    total += score;
    out.sift_recognised = out.sift_recognised || r.verified;
    out.sift_matches = std::max(out.sift_matches, r.sift_matches);
    if (score > best) {
      best = score;
      out.x = r.strongest.x;
      out.y = r.strongest.y;
      out.scale = scale;
    }
  }
  out.score = total / static_cast<double>(check.scales.size());
  out.recognised =
      out.score >= check.score || (out.sift_recognised && out.score >= check.sift_score);
  return out;
}

}  // namespace seekmap::runtime
