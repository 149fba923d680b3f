#ifndef SEEKMAP_CORE_COMMON_NAMES_H_
#define SEEKMAP_CORE_COMMON_NAMES_H_

#include <string>
#include <string_view>

#include "absl/status/statusor.h"

namespace seekmap {

// Longest label or name, bytes of UTF-8.
inline constexpr size_t kMaxLabelBytes = 64;

// Validates a user-visible label (room label, object name): trims leading
// and trailing ASCII spaces; the result must be 1..kMaxLabelBytes bytes of
// well-formed UTF-8 without control characters. Returns the trimmed label or
// InvalidArgument naming `field` ("name: must not be empty").
absl::StatusOr<std::string> NormalizeLabel(std::string_view field, std::string_view label);

// Validates a map name: 1..kMaxLabelBytes bytes of [A-Za-z0-9._-], not
// starting with '.' or '-' (map names appear in file names on export).
absl::Status ValidateMapName(std::string_view field, std::string_view name);

// Case-insensitive key used for uniqueness of labels (ASCII case folding;
// other UTF-8 bytes compare as they are).
std::string FoldCase(std::string_view label);

}  // namespace seekmap

#endif  // SEEKMAP_CORE_COMMON_NAMES_H_
