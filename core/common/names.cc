#include "core/common/names.h"

#include <cstdint>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace seekmap {
namespace {

// Returns true when `s` is well-formed UTF-8 (no overlongs, no surrogates,
// nothing above U+10FFFF) and has no C0/C1 control characters or DEL.
bool IsCleanUtf8(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<uint8_t>(s[i]);
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7F) return false;
      ++i;
      continue;
    }
    int extra = 0;
    uint32_t cp = 0;
    if ((c & 0xE0) == 0xC0) {
      extra = 1;
      cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      extra = 2;
      cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      extra = 3;
      cp = c & 0x07;
    } else {
      return false;
    }
    if (i + extra >= s.size()) return false;
    for (int k = 1; k <= extra; ++k) {
      const auto cc = static_cast<uint8_t>(s[i + k]);
      if ((cc & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3F);
    }
    static constexpr uint32_t kMinForLength[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMinForLength[extra] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    if (cp >= 0x80 && cp <= 0x9F) return false;  // C1 controls
    i += extra + 1;
  }
  return true;
}

}  // namespace

absl::StatusOr<std::string> NormalizeLabel(std::string_view field, std::string_view label) {
  while (!label.empty() && label.front() == ' ') label.remove_prefix(1);
  while (!label.empty() && label.back() == ' ') label.remove_suffix(1);
  if (label.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(std::string(field), ": must not be empty"));
  }
  if (label.size() > kMaxLabelBytes) {
    return absl::InvalidArgumentError(absl::StrCat(std::string(field), ": ", label.size(),
                                                   " bytes is longer than the limit of ",
                                                   kMaxLabelBytes));
  }
  if (!IsCleanUtf8(label)) {
    return absl::InvalidArgumentError(
        absl::StrCat(std::string(field), ": must be UTF-8 text without control characters"));
  }
  return std::string(label);
}

absl::Status ValidateMapName(std::string_view field, std::string_view name) {
  if (name.empty())
    return absl::InvalidArgumentError(absl::StrCat(std::string(field), ": must not be empty"));
  if (name.size() > kMaxLabelBytes) {
    return absl::InvalidArgumentError(absl::StrCat(std::string(field), ": ", name.size(),
                                                   " bytes is longer than the limit of ",
                                                   kMaxLabelBytes));
  }
  if (name.front() == '.' || name.front() == '-') {
    return absl::InvalidArgumentError(
        absl::StrCat(std::string(field), ": must not start with '.' or '-'"));
  }
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) {
      return absl::InvalidArgumentError(
          absl::StrCat(std::string(field), ": may contain only letters, digits, '.', '_' and '-'"));
    }
  }
  return absl::OkStatus();
}

std::string FoldCase(std::string_view label) {
  std::string out(label);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

}  // namespace seekmap
