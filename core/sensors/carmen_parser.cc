#include "core/sensors/carmen_parser.h"

#include <charconv>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"

namespace seekmap::sensors {
namespace {

// Every message ends "ipc_timestamp hostname logger_timestamp".
constexpr size_t kTrailerTokens = 3;
constexpr size_t kFlaserPoseTokens = 6;
constexpr size_t kOdomValueTokens = 6;
constexpr size_t kRawLaserHeaderTokens = 8;  // laser_type .. num_readings
// laser pose (3), robot pose (3), tv, rv, forward_safety, side_safety,
// turn_axis.
constexpr size_t kRobotLaserTailTokens = 11;
// Longer tokens are cut in error messages.
constexpr size_t kMaxQuotedChars = 40;

// This absl build has its own string_view type; StrCat and CHexEscape need it.
absl::string_view Absl(std::string_view s) { return absl::string_view(s.data(), s.size()); }

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

void Tokenize(std::string_view line, std::vector<std::string_view>* tokens) {
  tokens->clear();
  const size_t n = line.size();
  size_t i = 0;
  while (true) {
    while (i < n && IsSpace(line[i])) ++i;
    if (i == n) return;
    const size_t start = i;
    while (i < n && !IsSpace(line[i])) ++i;
    tokens->push_back(line.substr(start, i - start));
  }
}

// [A-Z][A-Z0-9_-]*
bool IsMessageName(std::string_view token) {
  if (token.empty() || !absl::ascii_isupper(static_cast<unsigned char>(token[0]))) return false;
  for (char c : token) {
    const auto u = static_cast<unsigned char>(c);
    if (!absl::ascii_isupper(u) && !absl::ascii_isdigit(u) && c != '_' && c != '-') return false;
  }
  return true;
}

std::string Quote(std::string_view token) {
  if (token.size() > kMaxQuotedChars) {
    return absl::StrCat("'", absl::CHexEscape(Absl(token.substr(0, kMaxQuotedChars))), "...'");
  }
  return absl::StrCat("'", absl::CHexEscape(Absl(token)), "'");
}

enum class NumberError { kOk, kNotANumber, kOutOfRange, kNotFinite };

NumberError ParseDouble(std::string_view text, double* value) {
  const char* first = text.data();
  const char* const last = first + text.size();
  // std::from_chars rejects a leading '+', which printf("%+f") writes.
  if (first != last && *first == '+') {
    ++first;
    if (first != last && *first == '-') return NumberError::kNotANumber;
  }
  if (first == last) return NumberError::kNotANumber;
  const auto [ptr, ec] = std::from_chars(first, last, *value);
  if (ec == std::errc::result_out_of_range) return NumberError::kOutOfRange;
  if (ec != std::errc() || ptr != last) return NumberError::kNotANumber;
  if (!std::isfinite(*value)) return NumberError::kNotFinite;
  return NumberError::kOk;
}

// Typed access to the tokens of one line. The first error is kept and every
// later access returns 0, so a parse function reads all fields and checks
// status() once.
class Fields {
 public:
  Fields(std::string_view type, const std::vector<std::string_view>& tokens)
      : type_(type), tokens_(tokens) {}

  size_t size() const { return tokens_.size(); }
  std::string_view token(size_t index) const { return tokens_[index]; }
  const absl::Status& status() const { return status_; }

  void Fail(std::string_view message) {
    if (status_.ok())
      status_ = absl::InvalidArgumentError(absl::StrCat(Absl(type_), ": ", Absl(message)));
  }

  // `item` >= 0 names an element of a list field: "range[item]".
  double Number(size_t index, std::string_view field, ptrdiff_t item = -1) {
    if (!status_.ok()) return 0.0;
    double value = 0.0;
    switch (ParseDouble(tokens_[index], &value)) {
      case NumberError::kOk:
        return value;
      case NumberError::kNotANumber:
        FailAt(index, field, item, "is not a number");
        break;
      case NumberError::kOutOfRange:
        FailAt(index, field, item, "is out of range");
        break;
      case NumberError::kNotFinite:
        FailAt(index, field, item, "is not a finite number");
        break;
    }
    return 0.0;
  }

  float Float(size_t index, std::string_view field, ptrdiff_t item) {
    const double value = Number(index, field, item);
    if (std::abs(value) > std::numeric_limits<float>::max()) {
      FailAt(index, field, item, "is out of float range");
      return 0.0f;
    }
    return static_cast<float>(value);
  }

  // A non-negative integer count of list items.
  size_t Count(size_t index, std::string_view field) {
    if (!status_.ok()) return 0;
    const std::string_view text = tokens_[index];
    long long value = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec == std::errc::result_out_of_range) {
      FailAt(index, field, -1, "is out of range");
      return 0;
    }
    if (ec != std::errc() || ptr != text.data() + text.size()) {
      FailAt(index, field, -1, "is not a non-negative integer");
      return 0;
    }
    if (value < 0) {
      FailAt(index, field, -1, "is negative");
      return 0;
    }
    return static_cast<size_t>(value);
  }

  // Trailer at `index`: ipc_timestamp hostname logger_timestamp.
  void Trailer(size_t index, double* timestamp_s, std::string* timestamp_text) {
    *timestamp_s = Number(index, "ipc_timestamp");
    Number(index + 2, "logger_timestamp");
    if (status_.ok()) timestamp_text->assign(tokens_[index]);
  }

  // Fails unless the line has exactly `expected` tokens; `what` lists the
  // fields expected after `after_index`.
  bool ExpectTokens(size_t expected, size_t after_index, std::string_view what) {
    if (!status_.ok()) return false;
    const size_t have = tokens_.size() - after_index - 1;
    const size_t want = expected - after_index - 1;
    if (tokens_.size() < expected) {
      Fail(absl::StrCat("expected ", want, " tokens after token ", after_index, " (", Absl(what),
                        "), found ", have, " tokens"));
      return false;
    }
    if (tokens_.size() > expected) {
      Fail(absl::StrCat("trailing junk: token ", expected, " ", Quote(tokens_[expected]),
                        " after logger_timestamp (expected ", expected, " tokens in all, found ",
                        tokens_.size(), ")"));
      return false;
    }
    return true;
  }

 private:
  void FailAt(size_t index, std::string_view field, ptrdiff_t item, std::string_view what) {
    if (!status_.ok()) return;
    const std::string name =
        item >= 0 ? absl::StrCat(Absl(field), "[", item, "]") : std::string(field);
    Fail(absl::StrCat("token ", index, " (", name, ") ", Quote(tokens_[index]), " ", Absl(what)));
  }

  std::string_view type_;
  const std::vector<std::string_view>& tokens_;
  absl::Status status_;
};

struct PoseFieldNames {
  std::string_view x, y, theta;
};
constexpr PoseFieldNames kPlainPose = {"x", "y", "theta"};
constexpr PoseFieldNames kOdomPose = {"odom_x", "odom_y", "odom_theta"};
constexpr PoseFieldNames kLaserPose = {"laser_x", "laser_y", "laser_theta"};
constexpr PoseFieldNames kRobotPose = {"robot_x", "robot_y", "robot_theta"};

// Reads `pose` from tokens index, index + 1, index + 2.
void ReadPose(Fields& fields, size_t index, const PoseFieldNames& names, Pose2* pose) {
  pose->x = fields.Number(index, names.x);
  pose->y = fields.Number(index + 1, names.y);
  pose->theta = fields.Number(index + 2, names.theta);
}

// ODOM x y theta tv rv accel ipc host logger
absl::StatusOr<std::optional<SensorMessage>> ParseOdom(Fields& fields) {
  constexpr size_t kTokens = 1 + kOdomValueTokens + kTrailerTokens;
  if (!fields.ExpectTokens(kTokens, 0,
                           "x y theta tv rv accel ipc_timestamp hostname logger_timestamp")) {
    return fields.status();
  }
  OdometryReading odom;
  ReadPose(fields, 1, kPlainPose, &odom.pose);
  odom.tv_mps = fields.Number(4, "tv");
  odom.rv_radps = fields.Number(5, "rv");
  fields.Number(6, "accel");
  fields.Trailer(7, &odom.timestamp_s, &odom.timestamp_text);
  if (!fields.status().ok()) return fields.status();
  return std::optional<SensorMessage>(std::move(odom));
}

// FLASER n r1..rn x y theta odom_x odom_y odom_theta ipc host logger
absl::StatusOr<std::optional<SensorMessage>> ParseFlaser(Fields& fields) {
  if (fields.size() < 2) {
    fields.Fail("missing token 1 (num_readings)");
    return fields.status();
  }
  const size_t n = fields.Count(1, "num_readings");
  if (!fields.status().ok()) return fields.status();
  const size_t rest = fields.size() - 2;
  if (n > rest || rest - n < kFlaserPoseTokens + kTrailerTokens) {
    fields.Fail(absl::StrCat("expected ", n,
                             " range readings, 6 pose values and 3 trailer tokens (",
                             n + kFlaserPoseTokens + kTrailerTokens,
                             " tokens) after num_readings, found ", rest, " tokens"));
    return fields.status();
  }
  if (!fields.ExpectTokens(2 + n + kFlaserPoseTokens + kTrailerTokens, 1,
                           "range readings, 6 pose values and 3 trailer tokens")) {
    return fields.status();
  }
  LaserScan scan;
  scan.angle_min_rad = -std::numbers::pi / 2.0;
  if (n >= 2) {
    scan.angle_increment_rad = std::numbers::pi / static_cast<double>(n % 2 == 0 ? n : n - 1);
  }
  scan.max_range_m = kFlaserMaxRangeM;
  scan.ranges_m.resize(n);
  for (size_t i = 0; i < n; ++i) {
    scan.ranges_m[i] = fields.Float(2 + i, "range", static_cast<ptrdiff_t>(i));
  }
  const size_t pose_index = 2 + n;
  scan.has_poses = true;
  ReadPose(fields, pose_index, kPlainPose, &scan.laser_pose);
  ReadPose(fields, pose_index + 3, kOdomPose, &scan.robot_pose);
  fields.Trailer(pose_index + kFlaserPoseTokens, &scan.timestamp_s, &scan.timestamp_text);
  if (!fields.status().ok()) return fields.status();
  return std::optional<SensorMessage>(std::move(scan));
}

// RAWLASERk    type start fov res max acc mode n r.. m rem.. ipc host logger
// ROBOTLASERk  as RAWLASERk, then laser_x laser_y laser_theta robot_x robot_y
//              robot_theta tv rv forward_safety side_safety turn_axis, then
//              ipc host logger.
absl::StatusOr<std::optional<SensorMessage>> ParseRawOrRobotLaser(Fields& fields,
                                                                  bool robot_laser) {
  constexpr size_t kCountIndex = kRawLaserHeaderTokens;  // num_readings
  if (fields.size() < kCountIndex + 1) {
    fields.Fail(absl::StrCat(
        "expected 8 header fields (laser_type start_angle fov angular_resolution max_range "
        "accuracy remission_mode num_readings) after the message name, found ",
        fields.size() - 1, " tokens"));
    return fields.status();
  }
  LaserScan scan;
  fields.Number(1, "laser_type");
  scan.angle_min_rad = fields.Number(2, "start_angle");
  fields.Number(3, "fov");
  scan.angle_increment_rad = fields.Number(4, "angular_resolution");
  scan.max_range_m = fields.Number(5, "max_range");
  fields.Number(6, "accuracy");
  fields.Number(7, "remission_mode");
  const size_t n = fields.Count(kCountIndex, "num_readings");
  if (!fields.status().ok()) return fields.status();

  const size_t tail = (robot_laser ? kRobotLaserTailTokens : 0) + kTrailerTokens;
  const std::string_view tail_text =
      robot_laser ? "11 pose/velocity/safety values and 3 trailer tokens" : "3 trailer tokens";
  size_t rest = fields.size() - kCountIndex - 1;
  if (n > rest || rest - n < 1 + tail) {
    fields.Fail(absl::StrCat("expected ", n, " range readings, num_remissions and ",
                             Absl(tail_text), " (at least ", n + 1 + tail,
                             " tokens) after num_readings, found ", rest, " tokens"));
    return fields.status();
  }
  const size_t remission_count_index = kCountIndex + 1 + n;
  const size_t m = fields.Count(remission_count_index, "num_remissions");
  if (!fields.status().ok()) return fields.status();
  rest = fields.size() - remission_count_index - 1;
  if (m > rest || rest - m < tail) {
    fields.Fail(absl::StrCat("expected ", m, " remission values and ", Absl(tail_text), " (",
                             m + tail, " tokens) after num_remissions (token ",
                             remission_count_index, "), found ", rest, " tokens"));
    return fields.status();
  }
  if (!fields.ExpectTokens(remission_count_index + 1 + m + tail, remission_count_index,
                           absl::StrCat("remission values and ", Absl(tail_text)))) {
    return fields.status();
  }
  if (m != 0 && m != n) {
    fields.Fail(absl::StrCat("token ", remission_count_index, " (num_remissions) says ", m,
                             " remission values for ", n,
                             " range readings; must be 0 or equal to num_readings"));
    return fields.status();
  }

  scan.ranges_m.resize(n);
  for (size_t i = 0; i < n; ++i) {
    scan.ranges_m[i] = fields.Float(kCountIndex + 1 + i, "range", static_cast<ptrdiff_t>(i));
  }
  scan.remissions.resize(m);
  for (size_t i = 0; i < m; ++i) {
    scan.remissions[i] =
        fields.Float(remission_count_index + 1 + i, "remission", static_cast<ptrdiff_t>(i));
  }
  size_t index = remission_count_index + 1 + m;
  if (robot_laser) {
    scan.has_poses = true;
    ReadPose(fields, index, kLaserPose, &scan.laser_pose);
    ReadPose(fields, index + 3, kRobotPose, &scan.robot_pose);
    fields.Number(index + 6, "tv");
    fields.Number(index + 7, "rv");
    fields.Number(index + 8, "forward_safety_dist");
    fields.Number(index + 9, "side_safety_dist");
    fields.Number(index + 10, "turn_axis");
    index += kRobotLaserTailTokens;
  }
  fields.Trailer(index, &scan.timestamp_s, &scan.timestamp_text);
  if (!fields.status().ok()) return fields.status();
  return std::optional<SensorMessage>(std::move(scan));
}

}  // namespace

absl::StatusOr<std::optional<SensorMessage>> ParseCarmenLine(std::string_view line) {
  // Reused per thread: a parse then allocates only the message it returns.
  thread_local std::vector<std::string_view> tokens;
  Tokenize(line, &tokens);
  if (tokens.empty() || tokens[0].front() == '#') return std::nullopt;

  const std::string_view type = tokens[0];
  Fields fields(type, tokens);
  if (type == "ODOM") return ParseOdom(fields);
  if (type == "FLASER") return ParseFlaser(fields);
  if (type.size() == 9 && type.substr(0, 8) == "RAWLASER" && type[8] >= '1' && type[8] <= '4') {
    return ParseRawOrRobotLaser(fields, /*robot_laser=*/false);
  }
  if (type == "ROBOTLASER1" || type == "ROBOTLASER2") {
    return ParseRawOrRobotLaser(fields, /*robot_laser=*/true);
  }
  if (IsMessageName(type)) return std::nullopt;
  return absl::InvalidArgumentError(
      absl::StrCat("token 0 ", Quote(type), " is not a CARMEN message name ([A-Z][A-Z0-9_-]*)"));
}

}  // namespace seekmap::sensors
