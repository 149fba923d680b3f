#ifndef SEEKMAP_DAEMON_CONVERT_OBJECT_MODEL_H_
#define SEEKMAP_DAEMON_CONVERT_OBJECT_MODEL_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "daemon/runtime/object_pipeline.h"

namespace seekmap::convert {

// Storage format of a taught object's models (seekmap.v1.StoredObjectModel).
inline constexpr uint32_t kObjectModelFormatVersion = 1;

std::string SerializeObjectModel(const runtime::ObjectModelData& model);

// FailedPrecondition naming the object for an unknown version or a corrupt
// blob (the shape and SIFT models are checked too).
absl::StatusOr<runtime::ObjectModelData> ParseObjectModel(const std::string& name,
                                                          uint32_t format_version,
                                                          const std::string& blob);

}  // namespace seekmap::convert

#endif  // SEEKMAP_DAEMON_CONVERT_OBJECT_MODEL_H_
