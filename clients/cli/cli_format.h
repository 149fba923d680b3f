// Human-readable formatting for the seekmap command-line client: aligned
// tables, local ISO-8601 times, binary-prefixed sizes and durations.
#ifndef SEEKMAP_CLIENTS_CLI_CLI_FORMAT_H_
#define SEEKMAP_CLIENTS_CLI_CLI_FORMAT_H_

#include <google/protobuf/timestamp.pb.h>

#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace seekmap::cli {

// "512 B", "1.5 KiB", "12.0 MiB", ... (powers of 1024, one decimal above bytes).
std::string FormatBytes(uint64_t bytes);

// Local time, ISO-8601 with the UTC offset and second precision:
// "2024-01-02T04:04:05+01:00". An unset (all-zero) timestamp gives "-".
// Uses the process's time zone (TZ), so not safe against concurrent setenv.
std::string FormatLocalTime(const google::protobuf::Timestamp& timestamp);

// "12.3 s" below a minute, then "4m 05s", "3h 04m 05s", "2d 03h 04m 05s".
std::string FormatDuration(double seconds);

// Microseconds as milliseconds with three decimals: 1500 -> "1.500".
std::string FormatMicrosAsMillis(uint64_t micros);

// Number of terminal columns `text` takes: UTF-8 code points, each counted as
// one column (no East Asian wide-character handling).
size_t DisplayWidth(std::string_view text);

// A table printed with columns separated by two spaces, a header row in
// capitals, and no trailing spaces. Cells are sanitised: control characters
// (which would break the layout) are shown as '?'.
class Table {
 public:
  enum class Align { kLeft, kRight };
  struct Column {
    std::string header;
    Align align = Align::kLeft;
  };

  explicit Table(std::vector<Column> columns);

  // `cells` must have exactly one entry per column (aborts otherwise: a
  // programming error).
  void AddRow(std::vector<std::string> cells);
  [[nodiscard]] bool empty() const { return rows_.empty(); }

  void Print(std::ostream& out) const;

 private:
  std::vector<Column> columns_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace seekmap::cli

#endif  // SEEKMAP_CLIENTS_CLI_CLI_FORMAT_H_
