#include "daemon/object_pipeline.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/vision/descriptors.h"
#include "core/vision/multi_set_detector.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "seekmap/v1/object_model.pb.h"

namespace seekmap::daemon {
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

void ToProto(const vision::ObjectModel& m, double train_scale, v1::StoredRfchModel* out) {
  out->set_descriptor_set(m.descriptors.name);
  for (const vision::Channel& c : m.descriptors.channels) {
    v1::StoredChannel* ch = out->add_channels();
    ch->set_kind(static_cast<int32_t>(c.kind));
    ch->set_sigma_px(c.sigma_px);
  }
  out->set_dims(m.clusters.dims);
  out->mutable_centres()->Add(m.clusters.centres.begin(), m.clusters.centres.end());
  out->mutable_radius_sq()->Add(m.clusters.radius_sq.begin(), m.clusters.radius_sq.end());
  out->set_d_max_px(m.d_max_px);
  out->mutable_histogram()->Add(m.histogram.begin(), m.histogram.end());
  out->set_image_width(m.image_width);
  out->set_image_height(m.image_height);
  out->set_object_width(m.object_width);
  out->set_object_height(m.object_height);
  out->set_threshold(m.threshold);
  out->set_self_vote(m.self_vote);
  out->set_train_scale(train_scale);
}

absl::StatusOr<vision::ObjectModel> FromProto(const std::string& name,
                                              const v1::StoredRfchModel& p) {
  vision::ObjectModel m;
  m.name = name;
  m.descriptors.name = p.descriptor_set();
  for (const auto& c : p.channels()) {
    if (c.kind() < static_cast<int>(vision::ChannelKind::kR) ||
        c.kind() > static_cast<int>(vision::ChannelKind::kLapG) || !(c.sigma_px() >= 0) ||
        !std::isfinite(c.sigma_px())) {
      return absl::FailedPreconditionError("stored object model has a bad descriptor channel");
    }
    m.descriptors.channels.push_back({static_cast<vision::ChannelKind>(c.kind()), c.sigma_px()});
  }
  const int dims = p.dims();
  const int clusters = p.radius_sq_size();
  if (dims != static_cast<int>(m.descriptors.channels.size()) || dims <= 0 || clusters <= 0 ||
      p.centres_size() != clusters * dims || p.histogram_size() != vision::NumPairBins(clusters) ||
      p.d_max_px() < 0) {
    return absl::FailedPreconditionError(
        "stored object model is corrupt (cluster, channel and histogram sizes disagree)");
  }
  m.clusters.dims = dims;
  m.clusters.centres.assign(p.centres().begin(), p.centres().end());
  m.clusters.radius_sq.assign(p.radius_sq().begin(), p.radius_sq().end());
  m.d_max_px = p.d_max_px();
  m.histogram.assign(p.histogram().begin(), p.histogram().end());
  m.image_width = p.image_width();
  m.image_height = p.image_height();
  m.object_width = p.object_width();
  m.object_height = p.object_height();
  m.threshold = p.threshold();
  m.self_vote = p.self_vote();
  return m;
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

ObjectPipelineOptions::ObjectPipelineOptions() {
  rfch.kmeans.alpha = 2.0;
  rfch.black_background = false;
  detector.window_object_fraction = 0.5;
  detector.scene_ratio = vision::SceneWeighting::kContrast;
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
  v1::StoredObjectModel stored;
  stored.set_format_version(kObjectModelFormatVersion);
  stored.set_detection_width_px(options.detection_width_px);
  stored.set_taught_width(image->cols);
  stored.set_taught_height(image->rows);
  const double base = DetectionScale(image->cols, options.detection_width_px);
  for (double train_scale : options.train_scales) {
    const double scale = base * train_scale;
    const cv::Mat bgr = Resized(*image, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    const cv::Mat mask = Resized(taught.segmentation.mask, scale, cv::INTER_NEAREST);
    for (const vision::DescriptorSet& set : sets) {
      absl::StatusOr<vision::ObjectModel> model =
          vision::TrainObjectModel(name, bgr, mask, set, options.rfch);
      if (!model.ok()) {
        return Invalid("object_image", absl::StrCat("cannot train a model at scale ", scale, ": ",
                                                    std::string(model.status().message())));
      }
      taught.clusters = model->clusters.size();
      ToProto(*model, train_scale, stored.add_rfch());
    }
  }
  {
    // The shape at detection scale (training scale 1), as RFCH sees it.
    const cv::Mat bgr = Resized(*image, base, base < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    const cv::Mat mask = Resized(taught.segmentation.mask, base, cv::INTER_NEAREST);
    absl::StatusOr<vision::ShapeModel> shape = vision::TrainShapeModel(bgr, mask);
    if (shape.ok()) {
      v1::StoredShapeModel* out = stored.mutable_shape();
      out->set_width(shape->width);
      out->set_height(shape->height);
      for (const vision::ShapeModel::Point& p : shape->points) {
        out->add_points(p.dx);
        out->add_points(p.dy);
        out->add_points(p.bin);
      }
    }  // else: too few edges; its hypotheses are not re-ranked.
  }
  // SIFT at the taught resolution: verification runs on full-resolution views.
  absl::StatusOr<vision::SiftModel> sift = vision::BuildSiftModel(*image, taught.segmentation.mask);
  if (sift.ok()) {
    taught.sift_keypoints = static_cast<int>(sift->keypoints.size());
    stored.set_sift_model(vision::SerializeSiftModel(*sift));
  }  // else: an untextured object; it is found by RFCH only.
  taught.model = stored.SerializeAsString();
  return taught;
}

absl::StatusOr<LoadedObject> ParseObjectModel(uint64_t object_id, const std::string& name,
                                              uint32_t format_version, const std::string& blob) {
  if (format_version != kObjectModelFormatVersion) {
    return absl::FailedPreconditionError(
        absl::StrCat("object '", name, "': stored model has format version ", format_version,
                     "; this build reads ", kObjectModelFormatVersion, " (teach it again)"));
  }
  v1::StoredObjectModel stored;
  if (!stored.ParseFromString(blob) || stored.format_version() != kObjectModelFormatVersion ||
      stored.rfch_size() == 0 || stored.detection_width_px() <= 0) {
    return absl::FailedPreconditionError(
        absl::StrCat("object '", name, "': stored model is corrupt"));
  }
  LoadedObject out;
  out.object_id = object_id;
  out.name = name;
  out.detection_width_px = stored.detection_width_px();
  std::map<double, size_t> group_of_scale;
  for (const auto& m : stored.rfch()) {
    absl::StatusOr<vision::ObjectModel> model = FromProto(name, m);
    if (!model.ok()) {
      return absl::FailedPreconditionError(
          absl::StrCat("object '", name, "': ", std::string(model.status().message())));
    }
    auto [it, added] = group_of_scale.emplace(m.train_scale(), out.rfch.size());
    if (added) out.rfch.emplace_back();
    out.rfch[it->second].push_back(*std::move(model));
  }
  if (stored.has_shape()) {
    const v1::StoredShapeModel& in = stored.shape();
    // Point counts fit the re-ranking's 16-bit match counts many times over.
    if (in.width() <= 0 || in.height() <= 0 || in.points_size() % 3 != 0 ||
        in.points_size() < 3 * 8 || in.points_size() > 3 * 4096) {
      return absl::FailedPreconditionError(
          absl::StrCat("object '", name, "': stored shape model is corrupt"));
    }
    vision::ShapeModel shape;
    shape.width = in.width();
    shape.height = in.height();
    for (int i = 0; i < in.points_size(); i += 3) {
      const int32_t dx = in.points(i), dy = in.points(i + 1), bin = in.points(i + 2);
      if (std::abs(dx) > 4096 || std::abs(dy) > 4096 || bin < 0 || bin > 7) {
        return absl::FailedPreconditionError(
            absl::StrCat("object '", name, "': stored shape model is corrupt"));
      }
      shape.points.push_back(
          {static_cast<int16_t>(dx), static_cast<int16_t>(dy), static_cast<uint8_t>(bin)});
    }
    out.shape = std::move(shape);
  }
  if (!stored.sift_model().empty()) {
    absl::StatusOr<vision::SiftModel> sift = vision::ParseSiftModel(stored.sift_model());
    if (!sift.ok()) {
      return absl::FailedPreconditionError(absl::StrCat(
          "object '", name, "': stored SIFT model: ", std::string(sift.status().message())));
    }
    out.sift = *std::move(sift);
  }
  return out;
}

absl::StatusOr<std::vector<ObjectDetectionResult>> DetectObjects(
    const cv::Mat& image, const std::vector<LoadedObject>& objects, bool verify,
    size_t max_hypotheses, bool vote_matrix, const ObjectPipelineOptions& options) {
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
      for (const vision::Hypothesis& h : vision::Hypotheses(best_votes, best_threshold)) {
        if (r.hypotheses.size() >= max_hypotheses) break;
        r.hypotheses.push_back(back(h));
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

}  // namespace seekmap::daemon
