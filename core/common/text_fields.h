// Whitespace-separated text records (g2o graphs, benchmark relations):
// field splitting and number parsing without allocation or locale.
#ifndef SEEKMAP_CORE_COMMON_TEXT_FIELDS_H_
#define SEEKMAP_CORE_COMMON_TEXT_FIELDS_H_

#include <charconv>
#include <cmath>
#include <string_view>
#include <system_error>
#include <vector>

namespace seekmap {

// The fields of `line` separated by runs of spaces and tabs.
inline std::vector<std::string_view> SplitWhitespaceFields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

// The whole of `field` as a finite double; false otherwise.
inline bool ParseFiniteDouble(std::string_view field, double* value) {
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, *value);
  return ec == std::errc() && ptr == end && std::isfinite(*value);
}

}  // namespace seekmap

#endif  // SEEKMAP_CORE_COMMON_TEXT_FIELDS_H_
