#include "core/mapping/map_server.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace seekmap::mapping {
namespace {

constexpr unsigned char kFree = 254;
constexpr unsigned char kOccupied = 0;
constexpr unsigned char kUnknownPixel = 205;

std::string Basename(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string Dirname(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

absl::Status WriteAtomically(const std::string& path, const std::string& contents) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return absl::UnavailableError(absl::StrCat(tmp, ": ", std::strerror(errno)));
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) return absl::DataLossError(absl::StrCat(tmp, ": write failed"));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    return absl::UnavailableError(absl::StrCat(path, ": rename: ", std::strerror(errno)));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ReadWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": ", std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Next whitespace-separated PGM header token, skipping '#' comments.
bool NextToken(const std::string& pgm, size_t* pos, std::string* token) {
  token->clear();
  while (*pos < pgm.size()) {
    const char c = pgm[*pos];
    if (c == '#') {
      while (*pos < pgm.size() && pgm[*pos] != '\n') ++*pos;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++*pos;
    } else {
      break;
    }
  }
  while (*pos < pgm.size() && !std::isspace(static_cast<unsigned char>(pgm[*pos]))) {
    token->push_back(pgm[(*pos)++]);
  }
  return !token->empty();
}

}  // namespace

MapServerFiles EncodeMapServer(const OccupancyGrid& grid, const std::string& image_name,
                               const MapServerOptions& options) {
  MapServerFiles files;
  files.pgm = absl::StrFormat("P5\n# seekmap occupancy grid %.3f m/px\n%d %d\n255\n",
                              grid.resolution_m, grid.width, grid.height);
  const size_t header = files.pgm.size();
  files.pgm.resize(header + static_cast<size_t>(grid.width) * grid.height);
  for (int row = 0; row < grid.height; ++row) {
    const int j = grid.height - 1 - row;  // image row 0 = top = largest y
    for (int i = 0; i < grid.width; ++i) {
      const int8_t v = grid.at(i, j);
      unsigned char pixel = kUnknownPixel;
      if (v >= 0) {
        const double p = v / 100.0;
        if (p > options.occupied_thresh) {
          pixel = kOccupied;
        } else if (p < options.free_thresh) {
          pixel = kFree;
        }
      }
      files.pgm[header + static_cast<size_t>(row) * grid.width + i] = static_cast<char>(pixel);
    }
  }
  files.yaml = absl::StrFormat(
      "image: %s\nresolution: %.6f\norigin: [%.6f, %.6f, 0.0]\nnegate: 0\noccupied_thresh: "
      "%.3f\nfree_thresh: %.3f\nmode: trinary\n",
      image_name, grid.resolution_m, grid.origin.x(), grid.origin.y(), options.occupied_thresh,
      options.free_thresh);
  return files;
}

absl::StatusOr<OccupancyGrid> DecodeMapServer(const std::string& pgm, const std::string& yaml) {
  double resolution = 0.0, occupied_thresh = 0.65, free_thresh = 0.196;
  double origin[3] = {0.0, 0.0, 0.0};
  bool have_resolution = false, have_origin = false;
  int negate = 0;
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(yaml, '\n')) {
    ++line_number;
    line = absl::StripAsciiWhitespace(line);
    if (line.empty() || line[0] == '#') continue;
    const size_t colon = line.find(':');
    if (colon == absl::string_view::npos) {
      return absl::InvalidArgumentError(absl::StrCat("yaml line ", line_number, ": no 'key:'"));
    }
    const absl::string_view key = absl::StripAsciiWhitespace(line.substr(0, colon));
    const absl::string_view value = absl::StripAsciiWhitespace(line.substr(colon + 1));
    auto bad = [&](const char* what) {
      return absl::InvalidArgumentError(
          absl::StrCat("yaml line ", line_number, ": ", std::string(key), ": ", what));
    };
    if (key == "resolution") {
      if (!absl::SimpleAtod(value, &resolution) || !(resolution > 0.0)) return bad("not > 0");
      have_resolution = true;
    } else if (key == "origin") {
      absl::string_view list = value;
      if (!absl::ConsumePrefix(&list, "[") || !absl::ConsumeSuffix(&list, "]")) {
        return bad("expected [x, y, yaw]");
      }
      const std::vector<absl::string_view> parts = absl::StrSplit(list, ',');
      if (parts.size() != 3) return bad("expected 3 numbers");
      for (int k = 0; k < 3; ++k) {
        if (!absl::SimpleAtod(absl::StripAsciiWhitespace(parts[k]), &origin[k])) {
          return bad("not a number");
        }
      }
      have_origin = true;
    } else if (key == "negate") {
      if (!absl::SimpleAtoi(value, &negate) || (negate != 0 && negate != 1)) return bad("not 0/1");
    } else if (key == "occupied_thresh") {
      if (!absl::SimpleAtod(value, &occupied_thresh)) return bad("not a number");
    } else if (key == "free_thresh") {
      if (!absl::SimpleAtod(value, &free_thresh)) return bad("not a number");
    }
  }
  if (!have_resolution) return absl::InvalidArgumentError("yaml: resolution missing");
  if (!have_origin) return absl::InvalidArgumentError("yaml: origin missing");
  if (origin[2] != 0.0) return absl::InvalidArgumentError("yaml: origin yaw != 0 unsupported");

  size_t pos = 0;
  std::string magic, w, h, maxval;
  if (!NextToken(pgm, &pos, &magic) || magic != "P5") {
    return absl::InvalidArgumentError("pgm byte 0: not a binary PGM (P5)");
  }
  int width = 0, height = 0, max_value = 0;
  if (!NextToken(pgm, &pos, &w) || !absl::SimpleAtoi(w, &width) || width < 0 ||
      !NextToken(pgm, &pos, &h) || !absl::SimpleAtoi(h, &height) || height < 0 ||
      !NextToken(pgm, &pos, &maxval) || !absl::SimpleAtoi(maxval, &max_value) || max_value != 255) {
    return absl::InvalidArgumentError(
        absl::StrCat("pgm byte ", pos, ": bad header (need width height 255)"));
  }
  ++pos;  // the single whitespace after maxval
  const size_t need = static_cast<size_t>(width) * height;
  if (pgm.size() < pos + need) {
    return absl::InvalidArgumentError(absl::StrCat("pgm byte ", pgm.size(), ": truncated, need ",
                                                   need, " pixels from byte ", pos));
  }
  OccupancyGrid grid;
  grid.resolution_m = resolution;
  grid.origin = Eigen::Vector2d(origin[0], origin[1]);
  grid.width = width;
  grid.height = height;
  grid.cells.resize(need);
  for (int row = 0; row < height; ++row) {
    const int j = height - 1 - row;
    for (int i = 0; i < width; ++i) {
      const unsigned char pixel =
          static_cast<unsigned char>(pgm[pos + static_cast<size_t>(row) * width + i]);
      const double p = negate ? pixel / 255.0 : (255.0 - pixel) / 255.0;
      int8_t v = OccupancyGrid::kUnknown;
      if (p > occupied_thresh) {
        v = 100;
      } else if (p < free_thresh) {
        v = 0;
      }
      grid.cells[static_cast<size_t>(j) * width + i] = v;
    }
  }
  return grid;
}

absl::Status WriteMapServer(const OccupancyGrid& grid, const std::string& prefix,
                            const MapServerOptions& options) {
  const std::string pgm_path = prefix + ".pgm";
  const MapServerFiles files = EncodeMapServer(grid, Basename(pgm_path), options);
  if (absl::Status s = WriteAtomically(pgm_path, files.pgm); !s.ok()) return s;
  return WriteAtomically(prefix + ".yaml", files.yaml);
}

absl::StatusOr<OccupancyGrid> ReadMapServer(const std::string& yaml_path) {
  absl::StatusOr<std::string> yaml = ReadWhole(yaml_path);
  if (!yaml.ok()) return yaml.status();
  std::string image;
  for (absl::string_view line : absl::StrSplit(*yaml, '\n')) {
    line = absl::StripAsciiWhitespace(line);
    if (absl::ConsumePrefix(&line, "image:")) image = std::string(absl::StripAsciiWhitespace(line));
  }
  if (image.empty()) return absl::InvalidArgumentError(absl::StrCat(yaml_path, ": image missing"));
  const std::string pgm_path = image[0] == '/' ? image : Dirname(yaml_path) + image;
  absl::StatusOr<std::string> pgm = ReadWhole(pgm_path);
  if (!pgm.ok()) return pgm.status();
  absl::StatusOr<OccupancyGrid> grid = DecodeMapServer(*pgm, *yaml);
  if (!grid.ok()) {
    return absl::Status(grid.status().code(),
                        absl::StrCat(yaml_path, " / ", pgm_path, ": ", grid.status().message()));
  }
  return grid;
}

}  // namespace seekmap::mapping
