#include "daemon/convert/object_model.h"

#include <cmath>
#include <cstdlib>
#include <utility>

#include "absl/strings/str_cat.h"
#include "seekmap/v1/object_model.pb.h"

namespace seekmap::convert {
namespace {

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

}  // namespace

std::string SerializeObjectModel(const runtime::ObjectModelData& model) {
  v1::StoredObjectModel stored;
  stored.set_format_version(kObjectModelFormatVersion);
  stored.set_detection_width_px(model.detection_width_px);
  stored.set_taught_width(model.taught_width);
  stored.set_taught_height(model.taught_height);
  for (const runtime::ObjectModelData::Rfch& m : model.rfch) {
    ToProto(m.model, m.train_scale, stored.add_rfch());
  }
  if (model.shape) {
    v1::StoredShapeModel* out = stored.mutable_shape();
    out->set_width(model.shape->width);
    out->set_height(model.shape->height);
    for (const vision::ShapeModel::Point& p : model.shape->points) {
      out->add_points(p.dx);
      out->add_points(p.dy);
      out->add_points(p.bin);
    }
  }
  if (model.sift) stored.set_sift_model(vision::SerializeSiftModel(*model.sift));
  return stored.SerializeAsString();
}

absl::StatusOr<runtime::ObjectModelData> ParseObjectModel(const std::string& name,
                                                          uint32_t format_version,
                                                          const std::string& blob) {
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
  runtime::ObjectModelData out;
  out.detection_width_px = stored.detection_width_px();
  out.taught_width = stored.taught_width();
  out.taught_height = stored.taught_height();
  for (const auto& m : stored.rfch()) {
    absl::StatusOr<vision::ObjectModel> model = FromProto(name, m);
    if (!model.ok()) {
      return absl::FailedPreconditionError(
          absl::StrCat("object '", name, "': ", std::string(model.status().message())));
    }
    out.rfch.push_back({m.train_scale(), *std::move(model)});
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

}  // namespace seekmap::convert
