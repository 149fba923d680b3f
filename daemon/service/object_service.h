#ifndef SEEKMAP_DAEMON_SERVICE_OBJECT_SERVICE_H_
#define SEEKMAP_DAEMON_SERVICE_OBJECT_SERVICE_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "daemon/service/context.h"
#include "seekmap/v1/object_service.pb.h"

namespace seekmap::service {

// The stored objects named in `names` (case-insensitive; all when empty),
// loaded for detection, sorted by name. NotFound when none is taught;
// InvalidArgument "<field>[i]: no object named '...'" for an unknown name.
absl::StatusOr<std::vector<runtime::LoadedObject>> LoadTaughtObjects(
    store::Store& store, const google::protobuf::RepeatedPtrField<std::string>& names,
    std::string_view field);

// seekmap.v1.ObjectService: teaching objects (runtime/object_pipeline.h),
// detecting them in a picture, and the catalogue in the store.
class ObjectService {
 public:
  explicit ObjectService(ServiceContext* context) : ctx_(context) {}

  absl::Status TeachObject(const v1::TeachObjectRequest& req,
                           v1::TeachObjectResponse* resp) noexcept;
  absl::Status DetectObjects(const v1::DetectObjectsRequest& req,
                             v1::DetectObjectsResponse* resp) noexcept;
  absl::Status ListObjects(const v1::ListObjectsRequest& req,
                           v1::ListObjectsResponse* resp) noexcept;
  absl::Status GetObject(const v1::GetObjectRequest& req, v1::Object* resp) noexcept;
  absl::Status RenameObject(const v1::RenameObjectRequest& req, v1::Object* resp) noexcept;
  absl::Status DeleteObject(const v1::DeleteObjectRequest& req,
                            v1::DeleteObjectResponse* resp) noexcept;

 private:
  ServiceContext* ctx_;
};

}  // namespace seekmap::service

#endif  // SEEKMAP_DAEMON_SERVICE_OBJECT_SERVICE_H_
