#include "clients/cli/cli_format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <iterator>
#include <utility>

#include "core/common/check.h"

namespace seekmap::cli {
namespace {

// snprintf into a std::string; every format used here fits in 64 bytes.
template <typename... Args>
std::string Format(const char* format, Args... args) {
  char buffer[64];
  const int n = std::snprintf(buffer, sizeof(buffer), format, args...);
  if (n < 0) return {};
  return std::string(buffer, std::min<size_t>(static_cast<size_t>(n), sizeof(buffer) - 1));
}

std::string Sanitize(std::string cell) {
  for (char& c : cell) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) c = '?';
  }
  return cell;
}

}  // namespace

std::string FormatBytes(uint64_t bytes) {
  if (bytes < 1024) return Format("%llu B", static_cast<unsigned long long>(bytes));
  static constexpr const char* kUnits[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double value = static_cast<double>(bytes) / 1024.0;
  size_t unit = 0;
  // 1023.95 would print as "1024.0": move up a unit before that happens.
  while (value >= 1023.95 && unit + 1 < std::size(kUnits)) {
    value /= 1024.0;
    ++unit;
  }
  return Format("%.1f %s", value, kUnits[unit]);
}

std::string FormatLocalTime(const google::protobuf::Timestamp& timestamp) {
  if (timestamp.seconds() == 0 && timestamp.nanos() == 0) return "-";
  const auto seconds = static_cast<std::time_t>(timestamp.seconds());
  std::tm local{};
  if (localtime_r(&seconds, &local) == nullptr) {
    return Format("@%lld", static_cast<long long>(timestamp.seconds()));
  }
  char date_time[32];
  char offset[16];
  const size_t n = std::strftime(date_time, sizeof(date_time), "%Y-%m-%dT%H:%M:%S", &local);
  const size_t m = std::strftime(offset, sizeof(offset), "%z", &local);
  std::string text(date_time, n);
  // strftime's %z is "+0100"; ISO-8601 extended format wants "+01:00".
  if (m == 5) {
    text.append(offset, 3);
    text += ':';
    text.append(offset + 3, 2);
  } else {
    text.append(offset, m);
  }
  return text;
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "-";
  if (seconds < 60) return Format("%.1f s", seconds);
  auto total = static_cast<unsigned long long>(seconds);
  const unsigned long long s = total % 60;
  total /= 60;
  const unsigned long long m = total % 60;
  total /= 60;
  const unsigned long long h = total % 24;
  const unsigned long long d = total / 24;
  if (d > 0) return Format("%llud %02lluh %02llum %02llus", d, h, m, s);
  if (h > 0) return Format("%lluh %02llum %02llus", h, m, s);
  return Format("%llum %02llus", m, s);
}

std::string FormatMicrosAsMillis(uint64_t micros) {
  return Format("%llu.%03llu", static_cast<unsigned long long>(micros / 1000),
                static_cast<unsigned long long>(micros % 1000));
}

size_t DisplayWidth(std::string_view text) {
  // Count every byte that is not a UTF-8 continuation byte (10xxxxxx).
  return static_cast<size_t>(std::count_if(text.begin(), text.end(), [](char c) {
    return (static_cast<unsigned char>(c) & 0xc0) != 0x80;
  }));
}

Table::Table(std::vector<Column> columns) : columns_(std::move(columns)) {}

void Table::AddRow(std::vector<std::string> cells) {
  SEEKMAP_CHECK(cells.size() == columns_.size(), "table row has %zu cells, expected %zu",
                cells.size(), columns_.size());
  for (std::string& cell : cells) cell = Sanitize(std::move(cell));
  rows_.push_back(std::move(cells));
}

void Table::Print(std::ostream& out) const {
  std::vector<size_t> widths(columns_.size());
  for (size_t c = 0; c < columns_.size(); ++c) {
    widths[c] = DisplayWidth(columns_[c].header);
    for (const auto& row : rows_) widths[c] = std::max(widths[c], DisplayWidth(row[c]));
  }
  auto print_row = [&](const std::vector<std::string>& cells) {
    std::string line;
    for (size_t c = 0; c < cells.size(); ++c) {
      const size_t pad = widths[c] - DisplayWidth(cells[c]);
      if (c > 0) line += "  ";
      if (columns_[c].align == Align::kRight) {
        line.append(pad, ' ');
        line += cells[c];
      } else {
        line += cells[c];
        line.append(pad, ' ');
      }
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out << line << "\n";
  };
  std::vector<std::string> headers;
  headers.reserve(columns_.size());
  for (const Column& column : columns_) headers.push_back(column.header);
  print_row(headers);
  for (const auto& row : rows_) print_row(row);
}

}  // namespace seekmap::cli
