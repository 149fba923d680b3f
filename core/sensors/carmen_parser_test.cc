#include "core/sensors/carmen_parser.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::sensors {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;

// Ranges 1.00, 1.01, ... as a space-separated list of `n` values.
std::string Ranges(int n) {
  std::vector<std::string> values;
  for (int i = 0; i < n; ++i) values.push_back(absl::StrCat(1.0 + 0.01 * i));
  return absl::StrJoin(values, " ");
}

std::string FlaserLine(int n) {
  return absl::StrCat("FLASER ", n, " ", Ranges(n),
                      " 1.5 -2.5 0.25 1.25 -2.75 0.5 976052858.109126 nohost 0.771842");
}

LaserScan ParseScan(std::string_view line) {
  const absl::StatusOr<std::optional<SensorMessage>> parsed = ParseCarmenLine(line);
  EXPECT_TRUE(parsed.ok()) << parsed.status();
  if (!parsed.ok() || !parsed->has_value()) {
    ADD_FAILURE() << "no message from: " << line;
    return LaserScan();
  }
  if (!std::holds_alternative<LaserScan>(**parsed)) {
    ADD_FAILURE() << "not a LaserScan: " << line;
    return LaserScan();
  }
  return std::get<LaserScan>(**parsed);
}

OdometryReading ParseOdom(std::string_view line) {
  const absl::StatusOr<std::optional<SensorMessage>> parsed = ParseCarmenLine(line);
  EXPECT_TRUE(parsed.ok()) << parsed.status();
  if (!parsed.ok() || !parsed->has_value() || !std::holds_alternative<OdometryReading>(**parsed)) {
    ADD_FAILURE() << "no OdometryReading from: " << line;
    return OdometryReading();
  }
  return std::get<OdometryReading>(**parsed);
}

TEST(CarmenParserTest, Odom) {
  const OdometryReading odom =
      ParseOdom("ODOM 1.5 -2.25 0.125 0.3 -0.05 0.000000 976052857.337284 nohost 0.000000");
  EXPECT_DOUBLE_EQ(odom.pose.x, 1.5);
  EXPECT_DOUBLE_EQ(odom.pose.y, -2.25);
  EXPECT_DOUBLE_EQ(odom.pose.theta, 0.125);
  EXPECT_DOUBLE_EQ(odom.tv_mps, 0.3);
  EXPECT_DOUBLE_EQ(odom.rv_radps, -0.05);
  EXPECT_DOUBLE_EQ(odom.timestamp_s, 976052857.337284);
  EXPECT_EQ(odom.timestamp_text, "976052857.337284");
}

TEST(CarmenParserTest, OdomToleratesCrLfTabsAndRepeatedSpaces) {
  const OdometryReading odom = ParseOdom("  ODOM\t1 2  3 4 5 6\t100.5 host 7\r\n");
  EXPECT_DOUBLE_EQ(odom.pose.theta, 3.0);
  EXPECT_EQ(odom.timestamp_text, "100.5");
}

TEST(CarmenParserTest, ExponentsAndLeadingPlusAreAccepted) {
  const OdometryReading odom = ParseOdom("ODOM 1e-3 -2.5E+02 +0.5 1E2 .5 0 1.0e2 h 1e0");
  EXPECT_DOUBLE_EQ(odom.pose.x, 0.001);
  EXPECT_DOUBLE_EQ(odom.pose.y, -250.0);
  EXPECT_DOUBLE_EQ(odom.pose.theta, 0.5);
  EXPECT_DOUBLE_EQ(odom.tv_mps, 100.0);
  EXPECT_DOUBLE_EQ(odom.rv_radps, 0.5);
  EXPECT_DOUBLE_EQ(odom.timestamp_s, 100.0);
  EXPECT_EQ(odom.timestamp_text, "1.0e2");
}

TEST(CarmenParserTest, Flaser180) {
  const LaserScan scan = ParseScan(FlaserLine(180));
  ASSERT_EQ(scan.ranges_m.size(), 180u);
  EXPECT_FLOAT_EQ(scan.ranges_m[0], 1.0f);
  EXPECT_FLOAT_EQ(scan.ranges_m[179], 2.79f);
  EXPECT_DOUBLE_EQ(scan.angle_min_rad, -kPi / 2);
  EXPECT_DOUBLE_EQ(scan.angle_increment_rad, kPi / 180);
  EXPECT_DOUBLE_EQ(scan.max_range_m, kFlaserMaxRangeM);
  EXPECT_TRUE(scan.remissions.empty());
  EXPECT_TRUE(scan.has_poses);
  EXPECT_DOUBLE_EQ(scan.laser_pose.x, 1.5);
  EXPECT_DOUBLE_EQ(scan.laser_pose.y, -2.5);
  EXPECT_DOUBLE_EQ(scan.laser_pose.theta, 0.25);
  EXPECT_DOUBLE_EQ(scan.robot_pose.x, 1.25);
  EXPECT_DOUBLE_EQ(scan.robot_pose.y, -2.75);
  EXPECT_DOUBLE_EQ(scan.robot_pose.theta, 0.5);
  EXPECT_DOUBLE_EQ(scan.timestamp_s, 976052858.109126);
  EXPECT_EQ(scan.timestamp_text, "976052858.109126");
}

TEST(CarmenParserTest, FlaserAngleConventions) {
  EXPECT_DOUBLE_EQ(ParseScan(FlaserLine(181)).angle_increment_rad, kPi / 180);
  EXPECT_DOUBLE_EQ(ParseScan(FlaserLine(360)).angle_increment_rad, kPi / 360);
  const LaserScan scan361 = ParseScan(FlaserLine(361));
  EXPECT_EQ(scan361.ranges_m.size(), 361u);
  EXPECT_DOUBLE_EQ(scan361.angle_min_rad, -kPi / 2);
  EXPECT_DOUBLE_EQ(scan361.angle_increment_rad, kPi / 360);
  // Last beam of 361 at +pi/2.
  EXPECT_NEAR(scan361.angle_min_rad + 360 * scan361.angle_increment_rad, kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(ParseScan(FlaserLine(4)).angle_increment_rad, kPi / 4);
  EXPECT_DOUBLE_EQ(ParseScan(FlaserLine(5)).angle_increment_rad, kPi / 4);
  EXPECT_DOUBLE_EQ(ParseScan(FlaserLine(1)).angle_increment_rad, 0.0);
  const LaserScan empty = ParseScan(FlaserLine(0));
  EXPECT_TRUE(empty.ranges_m.empty());
  EXPECT_DOUBLE_EQ(empty.angle_increment_rad, 0.0);
}

TEST(CarmenParserTest, RawLaser1) {
  const LaserScan scan = ParseScan(
      "RAWLASER1 0 -1.570796 3.141593 0.017453 81.900000 0.010000 0 3 1.5 2.5 81.91 0 "
      "1232658478.161285 zoidberg2 -0.055208");
  EXPECT_EQ(scan.ranges_m, (std::vector<float>{1.5f, 2.5f, 81.91f}));
  EXPECT_TRUE(scan.remissions.empty());
  EXPECT_DOUBLE_EQ(scan.angle_min_rad, -1.570796);
  EXPECT_DOUBLE_EQ(scan.angle_increment_rad, 0.017453);
  EXPECT_DOUBLE_EQ(scan.max_range_m, 81.9);
  EXPECT_FALSE(scan.has_poses);
  EXPECT_EQ(scan.timestamp_text, "1232658478.161285");
}

TEST(CarmenParserTest, RawLaser4WithRemissions) {
  const LaserScan scan =
      ParseScan("RAWLASER4 1 -2.0 4.0 0.5 30 0.01 1 2 1.0 2.0 2 0.25 0.75 12.5 h 0");
  EXPECT_EQ(scan.ranges_m, (std::vector<float>{1.0f, 2.0f}));
  EXPECT_EQ(scan.remissions, (std::vector<float>{0.25f, 0.75f}));
  EXPECT_DOUBLE_EQ(scan.max_range_m, 30.0);
}

TEST(CarmenParserTest, RobotLaser1WithoutRemissions) {
  const LaserScan scan = ParseScan(
      "ROBOTLASER1 0 -1.566433 3.141593 0.017453 81.900000 0.010000 0 3 14.150 6.730 81.910 0 "
      "0.22 0.01 0.02 0.5 0.6 0.7 0.1 0.2 0 0 0 1232658478.361 zoidberg2 0.14");
  EXPECT_EQ(scan.ranges_m, (std::vector<float>{14.15f, 6.73f, 81.91f}));
  EXPECT_TRUE(scan.remissions.empty());
  EXPECT_DOUBLE_EQ(scan.angle_min_rad, -1.566433);
  EXPECT_TRUE(scan.has_poses);
  EXPECT_DOUBLE_EQ(scan.laser_pose.x, 0.22);
  EXPECT_DOUBLE_EQ(scan.laser_pose.y, 0.01);
  EXPECT_DOUBLE_EQ(scan.laser_pose.theta, 0.02);
  EXPECT_DOUBLE_EQ(scan.robot_pose.x, 0.5);
  EXPECT_DOUBLE_EQ(scan.robot_pose.y, 0.6);
  EXPECT_DOUBLE_EQ(scan.robot_pose.theta, 0.7);
  EXPECT_DOUBLE_EQ(scan.timestamp_s, 1232658478.361);
  EXPECT_EQ(scan.timestamp_text, "1232658478.361");
}

TEST(CarmenParserTest, RobotLaser1WithRemissions) {
  const LaserScan scan = ParseScan(
      "ROBOTLASER1 0 -1.5 3.0 1.0 50 0.01 2 4 1 2 3 4 4 10 20 30 40 "
      "1 2 3 4 5 6 0.1 0.2 0.3 0.4 0.5 77.25 host 1.5");
  EXPECT_EQ(scan.ranges_m, (std::vector<float>{1, 2, 3, 4}));
  EXPECT_EQ(scan.remissions, (std::vector<float>{10, 20, 30, 40}));
  EXPECT_DOUBLE_EQ(scan.laser_pose.x, 1.0);
  EXPECT_DOUBLE_EQ(scan.robot_pose.theta, 6.0);
  EXPECT_EQ(scan.timestamp_text, "77.25");
}

TEST(CarmenParserTest, RobotLaser2IsParsedLikeRobotLaser1) {
  const LaserScan scan =
      ParseScan("ROBOTLASER2 0 -1.5 3.0 1.0 50 0.01 0 1 7 0 1 2 3 4 5 6 0 0 0 0 0 9 h 0");
  EXPECT_EQ(scan.ranges_m, (std::vector<float>{7}));
  EXPECT_DOUBLE_EQ(scan.robot_pose.x, 4.0);
}

TEST(CarmenParserTest, IgnoredLinesGiveNullopt) {
  for (const std::string_view line : {
           "",
           "   \t",
           "\r\n",
           "# message_name [message contents] ipc_timestamp ipc_hostname logger_timestamp",
           "#ODOM 1 2 3",
           "PARAM robot_frontlaser_offset 0.0 nohost 0",
           "SYNC tagname 1.0 host 2.0",
           "TRUEPOS 1 2 3 4 5 6 1.0 host 2.0",
           "NMEA-GGA 1 2 N 3 E 1 7 1.0 0 0 0 0 1.0 host 2.0",
           "RLASER 1 2.0 0 0 0 0 0 0 1.0 host 2.0",
           "RAWLASER5 whatever",
           "ROBOTLASER3 whatever",
           "GPS_X1 anything at all",
       }) {
    const absl::StatusOr<std::optional<SensorMessage>> parsed = ParseCarmenLine(line);
    ASSERT_TRUE(parsed.ok()) << "'" << line << "': " << parsed.status();
    EXPECT_FALSE(parsed->has_value()) << "'" << line << "'";
  }
}

struct MalformedCase {
  std::string name;
  std::string line;
  std::vector<std::string> expected_substrings;
};

std::ostream& operator<<(std::ostream& os, const MalformedCase& c) { return os << c.name; }

class CarmenParserMalformedTest : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(CarmenParserMalformedTest, IsInvalidArgumentWithUsefulMessage) {
  const absl::StatusOr<std::optional<SensorMessage>> parsed = ParseCarmenLine(GetParam().line);
  ASSERT_FALSE(parsed.ok()) << "accepted: " << GetParam().line;
  EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument);
  for (const std::string& expected : GetParam().expected_substrings) {
    EXPECT_THAT(std::string(parsed.status().message()), HasSubstr(expected));
  }
}

std::vector<MalformedCase> MalformedCases() {
  const std::string pose_and_trailer = " 1 2 3 4 5 6 100.0 host 0.5";
  return {
      {"LowercaseName", "odom 1 2 3 4 5 6 7 h 8", {"token 0 'odom' is not a CARMEN message name"}},
      {"NumberAsName", "12.5 ODOM", {"token 0 '12.5'"}},
      {"OdomNotANumber",
       "ODOM 1 2 abc 4 5 6 7 h 8",
       {"ODOM: token 3 (theta) 'abc' is not a number"}},
      {"OdomNumberWithSuffix", "ODOM 1.0x 2 3 4 5 6 7 h 8", {"token 1 (x) '1.0x' is not a number"}},
      {"OdomHex", "ODOM 0x10 2 3 4 5 6 7 h 8", {"token 1 (x) '0x10'"}},
      {"OdomPlusMinus", "ODOM +-1 2 3 4 5 6 7 h 8", {"token 1 (x) '+-1' is not a number"}},
      {"OdomLoneSign", "ODOM 1 - 3 4 5 6 7 h 8", {"token 2 (y) '-' is not a number"}},
      {"OdomNan", "ODOM 1 2 3 nan 5 6 7 h 8", {"token 4 (tv) 'nan' is not a finite number"}},
      {"OdomInf", "ODOM 1 2 3 4 -inf 6 7 h 8", {"token 5 (rv) '-inf' is not a finite number"}},
      {"OdomOverflow", "ODOM 1 2 3 4 5 1e999 7 h 8", {"token 6 (accel) '1e999' is out of range"}},
      {"OdomTooFewTokens", "ODOM 1 2 3", {"ODOM: expected", "found 3 tokens"}},
      {"OdomTrailingJunk",
       "ODOM 1 2 3 4 5 6 7 h 8 junk more",
       {"ODOM: trailing junk: token 10 'junk'", "found 12"}},
      {"OdomBadIpcTimestamp",
       "ODOM 1 2 3 4 5 6 12:00 h 8",
       {"token 7 (ipc_timestamp) '12:00' is not a number"}},
      {"OdomBadLoggerTimestamp",
       "ODOM 1 2 3 4 5 6 7 h x8",
       {"token 9 (logger_timestamp) 'x8' is not a number"}},
      {"FlaserMissingCount", "FLASER", {"FLASER: missing token 1 (num_readings)"}},
      {"FlaserTruncated",
       absl::StrCat("FLASER 180 ", Ranges(88), pose_and_trailer),
       {"FLASER: expected 180 range readings", "found 97 tokens"}},
      {"FlaserCountLargerThanLine",
       absl::StrCat("FLASER 1000000000 ", Ranges(3), pose_and_trailer),
       {"expected 1000000000 range readings", "found 12 tokens"}},
      {"FlaserNegativeCount",
       absl::StrCat("FLASER -3 ", Ranges(3), pose_and_trailer),
       {"FLASER: token 1 (num_readings) '-3' is negative"}},
      {"FlaserFractionalCount",
       absl::StrCat("FLASER 3.0 ", Ranges(3), pose_and_trailer),
       {"token 1 (num_readings) '3.0' is not a non-negative integer"}},
      {"FlaserHugeCount",
       absl::StrCat("FLASER 99999999999999999999 ", Ranges(3), pose_and_trailer),
       {"token 1 (num_readings) '99999999999999999999' is out of range"}},
      {"FlaserBadRange",
       absl::StrCat("FLASER 3 1.0 2.0 NaN", pose_and_trailer),
       {"FLASER: token 4 (range[2]) 'NaN' is not a finite number"}},
      {"FlaserRangeBeyondFloat",
       absl::StrCat("FLASER 3 1.0 1e39 2.0", pose_and_trailer),
       {"token 3 (range[1]) '1e39' is out of float range"}},
      {"FlaserBadOdomPose",
       "FLASER 2 1 2 1 2 3 4 y 6 100.0 host 0.5",
       {"token 8 (odom_y) 'y' is not a number"}},
      {"FlaserTrailingJunk",
       absl::StrCat("FLASER 3 ", Ranges(3), pose_and_trailer, " extra"),
       {"FLASER: trailing junk: token 14 'extra'"}},
      {"RawLaserShortHeader",
       "RAWLASER1 0 -1.5 3.1",
       {"RAWLASER1: expected 8 header fields", "found 3 tokens"}},
      {"RawLaserBadHeaderField",
       "RAWLASER2 0 -1.5 3.1 x 81.9 0.01 0 1 5 0 1.0 h 2",
       {"RAWLASER2: token 4 (angular_resolution) 'x' is not a number"}},
      {"RawLaserTruncatedRanges",
       "RAWLASER1 0 -1.5 3.1 0.01 81.9 0.01 0 10 1 2 3",
       {"RAWLASER1: expected 10 range readings", "found 3 tokens"}},
      {"RawLaserRemissionsTruncated",
       "RAWLASER1 0 -1.5 3.1 0.01 81.9 0.01 1 2 1 2 2 0.5 1.0 h 2",
       {"expected 2 remission values and 3 trailer tokens", "found 4 tokens"}},
      {"RawLaserRemissionCountMismatch",
       "RAWLASER1 0 -1.5 3.1 0.01 81.9 0.01 1 2 1 2 1 0.5 1.0 h 2",
       {"token 11 (num_remissions) says 1 remission values for 2 range readings"}},
      {"RawLaserBadRemission",
       "RAWLASER1 0 -1.5 3.1 0.01 81.9 0.01 1 2 1 2 2 0.5 inf 1.0 h 2",
       {"token 13 (remission[1]) 'inf' is not a finite number"}},
      {"RawLaserNegativeRemissionCount",
       "RAWLASER1 0 -1.5 3.1 0.01 81.9 0.01 1 2 1 2 -2 0.5 0.5 1.0 h 2",
       {"token 11 (num_remissions) '-2' is negative"}},
      {"RobotLaserMissingTail",
       "ROBOTLASER1 0 -1.5 3.1 0.01 81.9 0.01 0 2 1 2 0 1.0 h 2",
       {"ROBOTLASER1: expected 2 range readings, num_remissions and 11 pose/velocity/safety",
        "found 6 tokens"}},
      {"RobotLaserTrailingJunk",
       "ROBOTLASER1 0 -1.5 3.1 0.01 81.9 0.01 0 1 7 0 1 2 3 4 5 6 0 0 0 0 0 9 h 0 junk",
       {"ROBOTLASER1: trailing junk: token 25 'junk'"}},
      {"RobotLaserBadRobotPose",
       "ROBOTLASER1 0 -1.5 3.1 0.01 81.9 0.01 0 1 7 0 1 2 3 4 5 t 0 0 0 0 0 9 h 0",
       {"token 16 (robot_theta) 't' is not a number"}},
      {"LongTokenIsCut",
       absl::StrCat("ODOM ", std::string(100, 'z'), " 2 3 4 5 6 7 h 8"),
       {"token 1 (x) 'zzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzzz...' is not a number"}},
      {"ControlCharacterIsEscaped",
       std::string("ODOM 1\x01 2 3 4 5 6 7 h 8"),
       {"token 1 (x) '1\\x01' is not a number"}},
  };
}

INSTANTIATE_TEST_SUITE_P(All, CarmenParserMalformedTest, ::testing::ValuesIn(MalformedCases()),
                         [](const ::testing::TestParamInfo<MalformedCase>& info) {
                           return info.param.name;
                         });

// ---------------------------------------------------------------------------
// Real data: the whole of each benchmark log must parse.

std::filesystem::path DataDir() {
  const char* env = std::getenv("SEEKMAP_DATA");
  return (env != nullptr && env[0] != '\0') ? std::filesystem::path(env)
                                            : std::filesystem::path(SEEKMAP_DATA_DEFAULT);
}

struct RealLog {
  std::string name;
  std::string relative_path;
  uint64_t laser_scans;
  uint64_t odometry_readings;  // ODOM lines only
  size_t beams_min;
  size_t beams_max;
};

std::ostream& operator<<(std::ostream& os, const RealLog& log) { return os << log.name; }

class CarmenParserRealDataTest : public ::testing::TestWithParam<RealLog> {};

TEST_P(CarmenParserRealDataTest, WholeLogParsesWithoutMalformedLines) {
  const RealLog& log = GetParam();
  const std::filesystem::path path = DataDir() / log.relative_path;
  if (!std::filesystem::is_regular_file(path)) {
    std::cerr << "\n*** SKIPPED: real data not found at " << path
              << " (set SEEKMAP_DATA to the shared data directory) ***\n\n";
    GTEST_SKIP() << "SKIPPED: real data not found at " << path;
  }
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << "cannot open " << path;
  std::stringstream contents;
  contents << in.rdbuf();
  const std::string text = contents.str();

  uint64_t lines = 0, scans = 0, odometry = 0, ignored = 0, malformed = 0;
  std::vector<std::string> first_errors;
  size_t beams_min = SIZE_MAX, beams_max = 0;
  const auto start = std::chrono::steady_clock::now();
  size_t begin = 0;
  while (begin < text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + begin, end - begin);
    begin = end + 1;
    ++lines;
    const absl::StatusOr<std::optional<SensorMessage>> parsed = ParseCarmenLine(line);
    if (!parsed.ok()) {
      ++malformed;
      if (first_errors.size() < 5) {
        first_errors.push_back(
            absl::StrCat(path.string(), ":", lines, ": ", parsed.status().message()));
      }
      continue;
    }
    if (!parsed->has_value()) {
      ++ignored;
    } else if (const auto* scan = std::get_if<LaserScan>(&**parsed)) {
      ++scans;
      beams_min = std::min(beams_min, scan->ranges_m.size());
      beams_max = std::max(beams_max, scan->ranges_m.size());
    } else {
      ++odometry;
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << log.name << ": " << lines << " lines (" << text.size() << " bytes) parsed in "
            << seconds * 1e3 << " ms: " << scans << " laser scans, " << odometry << " odometry, "
            << ignored << " ignored, " << malformed << " malformed\n";
  RecordProperty("parse_ms", absl::StrCat(seconds * 1e3));

  EXPECT_EQ(malformed, 0u) << "first malformed lines:\n" << absl::StrJoin(first_errors, "\n");
  EXPECT_EQ(scans, log.laser_scans);
  EXPECT_EQ(odometry, log.odometry_readings);
  EXPECT_EQ(beams_min, log.beams_min);
  EXPECT_EQ(beams_max, log.beams_max);
  EXPECT_LT(seconds, 1.0) << "parsing " << log.name << " took " << seconds << " s";
}

INSTANTIATE_TEST_SUITE_P(
    RealLogs, CarmenParserRealDataTest,
    ::testing::Values(RealLog{"intel", "slam/intel/intel.clf", 13631, 26915, 180, 180},
                      RealLog{"aces", "slam/aces/aces.clf", 7374, 7375, 180, 180},
                      RealLog{"fr_clinic", "slam/fr-clinic/fr-clinic_robotlaser.clf", 6917, 0, 180,
                              181}),
    [](const ::testing::TestParamInfo<RealLog>& info) { return info.param.name; });

}  // namespace
}  // namespace seekmap::sensors
