#ifndef SEEKMAP_DAEMON_SERVICE_VALIDATE_H_
#define SEEKMAP_DAEMON_SERVICE_VALIDATE_H_

#include <string>

#include "absl/status/status.h"
#include "seekmap/v1/map_service.pb.h"
#include "seekmap/v1/object_service.pb.h"
#include "seekmap/v1/robot_service.pb.h"
#include "seekmap/v1/room_service.pb.h"

// Request validation, in one place: one function per request that checks
// every field it has and returns InvalidArgument naming the field
// ("rate_hz: must be in 0..50, got 70"). Names and labels are normalised
// into `*name` (core/common/names.h). Rules that need the map or the store
// (does the room exist?) are the services' own.
namespace seekmap::service {

absl::Status Validate(const v1::StreamPoseRequest& req);

absl::Status Validate(const v1::LabelRoomRequest& req, std::string* name);
absl::Status Validate(const v1::ClearLabelRequest& req);
absl::Status Validate(const v1::RoomAtRequest& req);
absl::Status Validate(const v1::AddPlaceRequest& req, std::string* name);

absl::Status Validate(const v1::TeachObjectRequest& req, std::string* name);
absl::Status Validate(const v1::DetectObjectsRequest& req);
absl::Status Validate(const v1::GetObjectRequest& req);
absl::Status Validate(const v1::RenameObjectRequest& req, std::string* name);
absl::Status Validate(const v1::DeleteObjectRequest& req);

absl::Status Validate(const v1::GetMapRequest& req);
absl::Status Validate(const v1::ExportMapRequest& req);
absl::Status Validate(const v1::SaveMapRequest& req);
absl::Status Validate(const v1::LoadMapRequest& req);
absl::Status Validate(const v1::NewMapRequest& req);
absl::Status Validate(const v1::DeleteMapRequest& req);
absl::Status Validate(const v1::GetTrajectoryRequest& req);

}  // namespace seekmap::service

#endif  // SEEKMAP_DAEMON_SERVICE_VALIDATE_H_
