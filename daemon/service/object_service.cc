#include "daemon/service/object_service.h"

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/common/names.h"
#include "core/common/status_macros.h"
#include "daemon/convert/api.h"
#include "daemon/convert/object_model.h"
#include "daemon/service/validate.h"

namespace seekmap::service {

absl::StatusOr<std::vector<runtime::LoadedObject>> LoadTaughtObjects(
    store::Store& store, const google::protobuf::RepeatedPtrField<std::string>& names,
    std::string_view field) {
  SEEKMAP_ASSIGN_OR_RETURN(const auto rows, store.ListObjectModels());
  if (rows.empty()) return absl::NotFoundError("no objects taught yet (TeachObject)");
  const auto named = [](const std::string& a, const std::string& b) {
    return FoldCase(a) == FoldCase(b);
  };
  for (int i = 0; i < names.size(); ++i) {
    if (std::none_of(rows.begin(), rows.end(),
                     [&](const auto& r) { return named(r.name, names[i]); })) {
      return absl::InvalidArgumentError(absl::StrCat(
          std::string(field), "[", i, "]: no object named '", names[i], "' (ListObjects)"));
    }
  }
  std::vector<runtime::LoadedObject> objects;
  for (const auto& row : rows) {
    if (!names.empty() && std::none_of(names.begin(), names.end(),
                                       [&](const std::string& n) { return named(n, row.name); })) {
      continue;
    }
    SEEKMAP_ASSIGN_OR_RETURN(runtime::ObjectModelData model,
                             convert::ParseObjectModel(row.name, row.model_version, row.model));
    objects.push_back(runtime::LoadObject(row.object_id, row.name, std::move(model)));
  }
  return objects;
}

absl::Status ObjectService::TeachObject(const v1::TeachObjectRequest& req,
                                        v1::TeachObjectResponse* resp) noexcept {
  return Guard("TeachObject", [&]() -> absl::Status {
    std::string name;
    SEEKMAP_RETURN_IF_ERROR(Validate(req, &name));
    SEEKMAP_ASSIGN_OR_RETURN(runtime::TaughtObject taught,
                             runtime::TeachObject(name, req.object_image(), req.background_image(),
                                                  req.mask_png(), req.dry_run(), ctx_->objects));
    convert::ToProto(taught, resp);
    v1::Object* object = resp->mutable_object();
    if (req.dry_run()) {
      object->set_name(name);
      object->set_thumbnail_png(taught.thumbnail_png);
      object->set_mask_png(taught.mask_png);
      return absl::OkStatus();
    }
    store::NewObject row;
    row.name = name;
    row.model_version = convert::kObjectModelFormatVersion;
    row.model = convert::SerializeObjectModel(*taught.model);
    row.thumbnail_png = taught.thumbnail_png;
    row.mask_png = taught.mask_png;
    SEEKMAP_ASSIGN_OR_RETURN(const store::ObjectRecord stored, ctx_->store->InsertObject(row));
    convert::ToProto(stored, object);
    object->set_thumbnail_png(taught.thumbnail_png);
    object->set_mask_png(taught.mask_png);
    return absl::OkStatus();
  });
}

absl::Status ObjectService::DetectObjects(const v1::DetectObjectsRequest& req,
                                          v1::DetectObjectsResponse* resp) noexcept {
  return Guard("DetectObjects", [&]() -> absl::Status {
    const auto start = std::chrono::steady_clock::now();
    SEEKMAP_RETURN_IF_ERROR(Validate(req));
    SEEKMAP_ASSIGN_OR_RETURN(const cv::Mat image, runtime::DecodeImage(req.image(), "image"));
    SEEKMAP_ASSIGN_OR_RETURN(const std::vector<runtime::LoadedObject> objects,
                             LoadTaughtObjects(*ctx_->store, req.names(), "names"));
    const size_t max_h = req.max_hypotheses() == 0 ? 10 : req.max_hypotheses();
    SEEKMAP_ASSIGN_OR_RETURN(const auto found,
                             runtime::DetectObjects(image, objects, req.verify(), max_h,
                                                    req.vote_matrix(), ctx_->objects));
    for (const auto& r : found) convert::ToProto(r, resp->add_detections());
    resp->set_elapsed_ms(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    return absl::OkStatus();
  });
}

absl::Status ObjectService::ListObjects(const v1::ListObjectsRequest&,
                                        v1::ListObjectsResponse* resp) noexcept {
  return Guard("ListObjects", [&]() -> absl::Status {
    SEEKMAP_ASSIGN_OR_RETURN(const auto objects, ctx_->store->ListObjects());
    for (const auto& o : objects) convert::ToProto(o, resp->add_objects());
    return absl::OkStatus();
  });
}

absl::Status ObjectService::GetObject(const v1::GetObjectRequest& req, v1::Object* resp) noexcept {
  return Guard("GetObject", [&]() -> absl::Status {
    SEEKMAP_RETURN_IF_ERROR(Validate(req));
    SEEKMAP_ASSIGN_OR_RETURN(const store::ObjectRecord object,
                             req.object_id() != 0 ? ctx_->store->GetObject(req.object_id(), true)
                                                  : ctx_->store->GetObjectByName(req.name(), true));
    convert::ToProto(object, resp);
    return absl::OkStatus();
  });
}

absl::Status ObjectService::RenameObject(const v1::RenameObjectRequest& req,
                                         v1::Object* resp) noexcept {
  return Guard("RenameObject", [&]() -> absl::Status {
    std::string name;
    SEEKMAP_RETURN_IF_ERROR(Validate(req, &name));
    SEEKMAP_ASSIGN_OR_RETURN(const store::ObjectRecord object,
                             ctx_->store->RenameObject(req.object_id(), name));
    convert::ToProto(object, resp);
    return absl::OkStatus();
  });
}

absl::Status ObjectService::DeleteObject(const v1::DeleteObjectRequest& req,
                                         v1::DeleteObjectResponse*) noexcept {
  return Guard("DeleteObject", [&]() -> absl::Status {
    SEEKMAP_RETURN_IF_ERROR(Validate(req));
    return ctx_->store->DeleteObject(req.object_id());
  });
}

}  // namespace seekmap::service
