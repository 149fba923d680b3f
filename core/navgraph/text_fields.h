// Internal: line and field splitting for the navgraph text formats (Debian's
// absl::StrSplit does not take std::string_view).
#ifndef SEEKMAP_CORE_NAVGRAPH_TEXT_FIELDS_H_
#define SEEKMAP_CORE_NAVGRAPH_TEXT_FIELDS_H_

#include <string_view>
#include <vector>

namespace seekmap::navgraph::internal {

// Splits on `sep`, keeping empty pieces (SplitKeepEmpty("a\n", '\n') is
// {"a", ""}).
inline std::vector<std::string_view> SplitKeepEmpty(std::string_view text, char sep) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t at = text.find(sep, start);
    if (at == std::string_view::npos) {
      out.push_back(text.substr(start));
      return out;
    }
    out.push_back(text.substr(start, at - start));
    start = at + 1;
  }
}

// Splits on runs of spaces, dropping empty fields.
inline std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> out;
  for (std::string_view piece : SplitKeepEmpty(line, ' ')) {
    if (!piece.empty()) out.push_back(piece);
  }
  return out;
}

}  // namespace seekmap::navgraph::internal

#endif  // SEEKMAP_CORE_NAVGRAPH_TEXT_FIELDS_H_
