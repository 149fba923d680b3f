#include "daemon/service/validate.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/common/names.h"
#include "core/common/status_macros.h"

namespace seekmap::service {
namespace {

absl::Status Invalid(const std::string& message) { return absl::InvalidArgumentError(message); }

absl::Status Label(const char* field, const std::string& text, std::string* out) {
  SEEKMAP_ASSIGN_OR_RETURN(*out, NormalizeLabel(field, text));
  return absl::OkStatus();
}

absl::Status NonZero(const char* field, uint64_t value) {
  if (value == 0) return Invalid(absl::StrCat(field, ": must be set (non-zero)"));
  return absl::OkStatus();
}

absl::Status AtMost(const char* field, uint64_t value, uint64_t max) {
  if (value > max) return Invalid(absl::StrCat(field, ": must be in 0..", max, ", got ", value));
  return absl::OkStatus();
}

bool Finite(const v1::Pose2D& p) {
  return std::isfinite(p.x_m()) && std::isfinite(p.y_m()) && std::isfinite(p.theta_rad());
}

}  // namespace

absl::Status Validate(const v1::StreamPoseRequest& req) {
  if (!std::isfinite(req.rate_hz()) || req.rate_hz() < 0.0 || req.rate_hz() > 50.0) {
    return Invalid(absl::StrCat("rate_hz: must be in 0..50, got ", req.rate_hz()));
  }
  return absl::OkStatus();
}

absl::Status Validate(const v1::LabelRoomRequest& req, std::string* name) {
  if (req.current_room() && req.room_id() != 0) {
    return Invalid("room_id: must be 0 (unset) when current_room is true");
  }
  if (!req.current_room() && req.room_id() == 0) {
    return Invalid("room_id: must be set (non-zero), or current_room true");
  }
  return Label("name", req.name(), name);
}

absl::Status Validate(const v1::ClearLabelRequest& req) {
  return NonZero("room_id", req.room_id());
}

absl::Status Validate(const v1::RoomAtRequest& req) {
  if (!std::isfinite(req.x_m()) || !std::isfinite(req.y_m())) {
    return Invalid("x_m, y_m: must be finite numbers");
  }
  return absl::OkStatus();
}

absl::Status Validate(const v1::AddPlaceRequest& req, std::string* name) {
  SEEKMAP_RETURN_IF_ERROR(Label("name", req.name(), name));
  if (req.has_pose() && !Finite(req.pose())) return Invalid("pose: must be finite numbers");
  return absl::OkStatus();
}

absl::Status Validate(const v1::TeachObjectRequest& req, std::string* name) {
  // The images are checked as they are decoded (runtime/object_pipeline.h),
  // naming their fields.
  return Label("name", req.name(), name);
}

absl::Status Validate(const v1::DetectObjectsRequest& req) {
  return AtMost("max_hypotheses", req.max_hypotheses(), 1000);
}

absl::Status Validate(const v1::GetObjectRequest& req) {
  if ((req.object_id() != 0) == !req.name().empty()) {
    return Invalid("object_id, name: set exactly one of them");
  }
  return absl::OkStatus();
}

absl::Status Validate(const v1::RenameObjectRequest& req, std::string* name) {
  SEEKMAP_RETURN_IF_ERROR(NonZero("object_id", req.object_id()));
  return Label("new_name", req.new_name(), name);
}

absl::Status Validate(const v1::DeleteObjectRequest& req) {
  return NonZero("object_id", req.object_id());
}

absl::Status Validate(const v1::GetMapRequest& req) {
  if (!v1::MapImageFormat_IsValid(req.format())) {
    return Invalid(absl::StrCat("format: unknown value ", req.format()));
  }
  return absl::OkStatus();
}

absl::Status Validate(const v1::ExportMapRequest& req) {
  if (req.name().empty()) return absl::OkStatus();  // the active map
  return ValidateMapName("name", req.name());
}

absl::Status Validate(const v1::SaveMapRequest& req) {
  if (req.name().empty()) return absl::OkStatus();  // the active map
  return ValidateMapName("name", req.name());
}

absl::Status Validate(const v1::LoadMapRequest& req) {
  SEEKMAP_RETURN_IF_ERROR(ValidateMapName("name", req.name()));
  if (req.has_initial_pose() && !Finite(req.initial_pose())) {
    return Invalid("initial_pose: must be finite");
  }
  return absl::OkStatus();
}

absl::Status Validate(const v1::NewMapRequest& req) { return ValidateMapName("name", req.name()); }

absl::Status Validate(const v1::DeleteMapRequest& req) {
  return ValidateMapName("name", req.name());
}

absl::Status Validate(const v1::GetTrajectoryRequest& req) {
  SEEKMAP_RETURN_IF_ERROR(AtMost("stride", req.stride(), 10000));
  return AtMost("max_poses", req.max_poses(), 1000000);
}

}  // namespace seekmap::service
