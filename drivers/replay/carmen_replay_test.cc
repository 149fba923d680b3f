#include "drivers/replay/carmen_replay.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::drivers {
namespace {

using sensors::LaserScan;
using sensors::OdometryReading;
using sensors::SensorMessage;

using std::chrono::milliseconds;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using Clock = std::chrono::steady_clock;

// An arbitrary start time; tests pass time points, they never sleep.
const Clock::time_point kStart = Clock::time_point() + std::chrono::hours(1);

std::string OdomLine(double t) {
  return absl::StrFormat("ODOM 1.0 2.0 0.5 0.1 0.0 0.0 %.6f nohost %.6f\n", t, t - 100.0);
}

std::string FlaserLine(double t) {
  return absl::StrFormat("FLASER 4 1.0 2.0 3.0 4.0 0.1 0.2 0.3 0.4 0.5 0.6 %.6f nohost %.6f\n", t,
                         t - 100.0);
}

double Timestamp(const SensorMessage& message) {
  return std::visit([](const auto& m) { return m.timestamp_s; }, message);
}

// A unique directory under ::testing::TempDir(), removed with its contents.
class ScratchDir {
 public:
  ScratchDir() {
    std::string base = ::testing::TempDir();
    if (base.empty() || base.back() != '/') base += '/';
    std::string pattern = base + "carmen_replay_test_XXXXXX";
    const char* made = ::mkdtemp(pattern.data());
    EXPECT_NE(made, nullptr) << "mkdtemp " << pattern;
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }

  std::string Path(const std::string& name) const { return absl::StrCat(path_, "/", name); }

  std::string Write(const std::string& name, const std::string& contents) const {
    const std::string path = Path(name);
    std::ofstream out(path, std::ios::binary);
    out << contents;
    EXPECT_TRUE(out.good()) << "writing " << path;
    return path;
  }

 private:
  std::string path_;
};

std::unique_ptr<CarmenReplay> OpenOrDie(const std::string& path, double speed,
                                        bool skip_malformed = false) {
  absl::StatusOr<std::unique_ptr<CarmenReplay>> source =
      CarmenReplay::Open({.path = path, .speed = speed, .skip_malformed = skip_malformed});
  EXPECT_TRUE(source.ok()) << source.status();
  return source.ok() ? std::move(*source) : nullptr;
}

std::vector<SensorMessage> PollAt(CarmenReplay& source, Clock::duration since_start,
                                  size_t max_messages = 1000) {
  std::vector<SensorMessage> out;
  source.Read(kStart + since_start, max_messages, &out);
  return out;
}

// 100.0 ODOM, 100.5 FLASER, 101.0 ODOM, 102.0 ODOM after two comment lines.
std::string PacingLog() {
  return absl::StrCat("# CARMEN log\n", "PARAM robot_frontlaser_offset 0.0 nohost 0\n",
                      OdomLine(100.0), FlaserLine(100.5), OdomLine(101.0), OdomLine(102.0));
}

TEST(CarmenReplayTest, PacesAtSpeed1) {
  ScratchDir dir;
  const std::string path = dir.Write("pacing.clf", PacingLog());
  auto source = OpenOrDie(path, 1.0);
  ASSERT_NE(source, nullptr);
  EXPECT_EQ(source->status().state, StreamState::kIdle);
  std::vector<SensorMessage> early;
  source->Read(kStart, 10, &early);
  EXPECT_TRUE(early.empty()) << "Poll before Start must emit nothing";

  source->Start(kStart);
  EXPECT_EQ(source->status().state, StreamState::kRunning);
  std::vector<SensorMessage> out = PollAt(*source, milliseconds(0));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<OdometryReading>(out[0]));
  EXPECT_DOUBLE_EQ(Timestamp(out[0]), 100.0);
  EXPECT_EQ(std::get<OdometryReading>(out[0]).timestamp_text, "100.000000");

  EXPECT_TRUE(PollAt(*source, milliseconds(499)).empty());
  out = PollAt(*source, milliseconds(500));
  ASSERT_EQ(out.size(), 1u);
  ASSERT_TRUE(std::holds_alternative<LaserScan>(out[0]));
  EXPECT_TRUE(std::get<LaserScan>(out[0]).has_poses);

  EXPECT_TRUE(PollAt(*source, milliseconds(999)).empty());
  out = PollAt(*source, milliseconds(2000));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_DOUBLE_EQ(Timestamp(out[0]), 101.0);
  EXPECT_DOUBLE_EQ(Timestamp(out[1]), 102.0);
  // That Poll had room for more, so it read on and found the end.
  EXPECT_EQ(source->status().state, StreamState::kFinished);
  EXPECT_TRUE(PollAt(*source, milliseconds(5000)).empty());
  const StreamStatus progress = source->status();
  EXPECT_EQ(progress.state, StreamState::kFinished);
  EXPECT_EQ(progress.description, path);
  EXPECT_EQ(progress.messages, 4u);
  EXPECT_EQ(progress.laser_scans, 1u);
  EXPECT_EQ(progress.odometry_readings, 4u) << "3 ODOM + 1 FLASER carrying odometry";
  EXPECT_EQ(progress.skipped, 0u);
  EXPECT_DOUBLE_EQ(progress.speed, 1.0);
  EXPECT_DOUBLE_EQ(progress.time_s, 2.0);
  EXPECT_DOUBLE_EQ(progress.duration_s, 2.0);
  EXPECT_DOUBLE_EQ(progress.fraction, 1.0);
  EXPECT_TRUE(progress.error.empty());
}

TEST(CarmenReplayTest, PacesAtSpeed10) {
  ScratchDir dir;
  auto source = OpenOrDie(dir.Write("pacing.clf", PacingLog()), 10.0);
  ASSERT_NE(source, nullptr);
  source->Start(kStart);
  EXPECT_EQ(PollAt(*source, milliseconds(0)).size(), 1u);
  EXPECT_TRUE(PollAt(*source, milliseconds(49)).empty());
  EXPECT_EQ(PollAt(*source, milliseconds(50)).size(), 1u);
  EXPECT_TRUE(PollAt(*source, milliseconds(99)).empty());
  EXPECT_EQ(PollAt(*source, milliseconds(100)).size(), 1u);
  EXPECT_TRUE(PollAt(*source, milliseconds(199)).empty());
  EXPECT_EQ(PollAt(*source, milliseconds(200)).size(), 1u);
  EXPECT_DOUBLE_EQ(source->status().time_s, 2.0);
}

TEST(CarmenReplayTest, StartTwiceKeepsTheFirstStart) {
  ScratchDir dir;
  auto source = OpenOrDie(dir.Write("pacing.clf", PacingLog()), 1.0);
  ASSERT_NE(source, nullptr);
  source->Start(kStart);
  source->Start(kStart + std::chrono::seconds(100));
  EXPECT_EQ(PollAt(*source, milliseconds(600)).size(), 2u);
}

TEST(CarmenReplayTest, MaxMessagesIsRespectedAtSpeed0) {
  ScratchDir dir;
  std::string log;
  for (int i = 0; i < 10; ++i) log += OdomLine(100.0 + 10.0 * i);
  auto source = OpenOrDie(dir.Write("many.clf", log), 0.0);
  ASSERT_NE(source, nullptr);
  source->Start(kStart);
  EXPECT_EQ(PollAt(*source, milliseconds(0), 3).size(), 3u);
  EXPECT_EQ(PollAt(*source, milliseconds(0), 0).size(), 0u);
  EXPECT_EQ(PollAt(*source, milliseconds(0), 4).size(), 4u);
  EXPECT_EQ(source->status().messages, 7u);
  EXPECT_EQ(PollAt(*source, milliseconds(0), 100).size(), 3u);
  EXPECT_EQ(source->status().state, StreamState::kFinished);
}

TEST(CarmenReplayTest, AppendsToTheOutputVector) {
  ScratchDir dir;
  auto source = OpenOrDie(dir.Write("pacing.clf", PacingLog()), 0.0);
  ASSERT_NE(source, nullptr);
  source->Start(kStart);
  std::vector<SensorMessage> out(2);
  source->Read(kStart, 100, &out);
  EXPECT_EQ(out.size(), 6u);
}

TEST(CarmenReplayTest, MalformedLineFailsWithFileAndLine) {
  ScratchDir dir;
  const std::string path =
      dir.Write("bad.clf", absl::StrCat("# header\n", OdomLine(100.0), OdomLine(101.0),
                                        "ODOM 1 2 abc 4 5 6 102.0 nohost 0\n", OdomLine(103.0)));
  auto source = OpenOrDie(path, 0.0);
  ASSERT_NE(source, nullptr);
  source->Start(kStart);
  EXPECT_EQ(PollAt(*source, milliseconds(0)).size(), 2u);
  StreamStatus progress = source->status();
  EXPECT_EQ(progress.state, StreamState::kFailed);
  EXPECT_EQ(progress.error, absl::StrCat(path, ":4: ODOM: token 3 (theta) 'abc' is not a number"));
  EXPECT_EQ(progress.messages, 2u);
  EXPECT_TRUE(PollAt(*source, milliseconds(0)).empty());
  EXPECT_EQ(source->status().state, StreamState::kFailed);
}

TEST(CarmenReplayTest, SkipMalformedCountsAndGoesOn) {
  ScratchDir dir;
  const std::string path = dir.Write(
      "bad.clf", absl::StrCat("# header\n", OdomLine(100.0), "ODOM 1 2 abc 4 5 6 102.0 nohost 0\n",
                              "FLASER 180 1 2 3\n", OdomLine(101.0), "garbage\n", OdomLine(103.0)));
  auto source = OpenOrDie(path, 0.0, /*skip_malformed=*/true);
  ASSERT_NE(source, nullptr);
  source->Start(kStart);
  EXPECT_EQ(PollAt(*source, milliseconds(0)).size(), 3u);
  const StreamStatus progress = source->status();
  EXPECT_EQ(progress.state, StreamState::kFinished);
  EXPECT_EQ(progress.skipped, 3u);
  EXPECT_EQ(progress.messages, 3u);
  EXPECT_TRUE(progress.error.empty());
}

TEST(CarmenReplayTest, SmallBackwardJitterIsClampedForPacing) {
  ScratchDir dir;
  const std::string path =
      dir.Write("jitter.clf",
                absl::StrCat(OdomLine(100.0), OdomLine(101.0), FlaserLine(100.2), OdomLine(101.5)));
  auto source = OpenOrDie(path, 1.0);
  ASSERT_NE(source, nullptr);
  source->Start(kStart);
  EXPECT_EQ(PollAt(*source, milliseconds(0)).size(), 1u);
  // 100.2 is paced as 101.0: not due before 1 s.
  EXPECT_TRUE(PollAt(*source, milliseconds(300)).empty());
  const std::vector<SensorMessage> out = PollAt(*source, milliseconds(1000));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_DOUBLE_EQ(Timestamp(out[1]), 100.2) << "messages keep their own timestamps";
  EXPECT_DOUBLE_EQ(source->status().time_s, 1.0);
  EXPECT_EQ(PollAt(*source, milliseconds(1500)).size(), 1u);
  EXPECT_EQ(source->status().state, StreamState::kFinished);
}

TEST(CarmenReplayTest, TimestampMoreThanOneSecondBackwardsIsMalformed) {
  ScratchDir dir;
  const std::string path = dir.Write(
      "back.clf", absl::StrCat(OdomLine(100.0), OdomLine(101.0), OdomLine(99.5), OdomLine(102.0)));
  auto source = OpenOrDie(path, 0.0);
  ASSERT_NE(source, nullptr);
  source->Start(kStart);
  EXPECT_EQ(PollAt(*source, milliseconds(0)).size(), 2u);
  const StreamStatus progress = source->status();
  EXPECT_EQ(progress.state, StreamState::kFailed);
  EXPECT_THAT(progress.error, StartsWith(absl::StrCat(path, ":3: timestamp 99.500000")));
  EXPECT_THAT(progress.error, HasSubstr("backwards"));

  auto skipping = OpenOrDie(path, 0.0, /*skip_malformed=*/true);
  ASSERT_NE(skipping, nullptr);
  skipping->Start(kStart);
  EXPECT_EQ(PollAt(*skipping, milliseconds(0)).size(), 3u);
  EXPECT_EQ(skipping->status().skipped, 1u);
  EXPECT_EQ(skipping->status().state, StreamState::kFinished);
}

TEST(CarmenReplayTest, ProgressFractionRisesToOne) {
  ScratchDir dir;
  std::string log = "# header\n";
  for (int i = 0; i < 20; ++i) log += (i % 2 == 0 ? OdomLine(100.0 + i) : FlaserLine(100.0 + i));
  log += "# trailer comment\n";
  auto source = OpenOrDie(dir.Write("progress.clf", log), 0.0);
  ASSERT_NE(source, nullptr);
  EXPECT_DOUBLE_EQ(source->status().fraction, 0.0);
  source->Start(kStart);
  double previous = 0.0;
  for (int i = 0; i < 20; ++i) {
    ASSERT_EQ(PollAt(*source, milliseconds(0), 1).size(), 1u);
    const double fraction = source->status().fraction;
    EXPECT_GT(fraction, previous);
    EXPECT_LT(fraction, 1.0);
    previous = fraction;
  }
  EXPECT_TRUE(PollAt(*source, milliseconds(0), 1).empty());
  const StreamStatus progress = source->status();
  EXPECT_EQ(progress.state, StreamState::kFinished);
  EXPECT_DOUBLE_EQ(progress.fraction, 1.0);
  EXPECT_EQ(progress.laser_scans, 10u);
  EXPECT_EQ(progress.odometry_readings, 20u);
  EXPECT_DOUBLE_EQ(progress.time_s, 19.0);
}

TEST(CarmenReplayTest, DurationIsFoundFromTheFileTail) {
  ScratchDir dir;
  std::string log = "# header\nPARAM a b nohost 0\n";
  for (int i = 0; i < 3000; ++i) log += OdomLine(1000.0 + 0.1 * i);  // ~190 KiB
  log += FlaserLine(1299.95);  // jitter: the maximum is 1299.95, not the last line
  log += OdomLine(1299.91);
  ASSERT_GT(log.size(), 128u * 1024);
  auto source = OpenOrDie(dir.Write("long.clf", log), 1.0);
  ASSERT_NE(source, nullptr);
  EXPECT_NEAR(source->status().duration_s, 299.95, 1e-6);

  // Last line without '\n', a long comment tail (more than one 64 KiB chunk).
  std::string tail_log = absl::StrCat(OdomLine(5.0), OdomLine(6.0), OdomLine(7.5));
  for (int i = 0; i < 2000; ++i) tail_log += "# a comment line that is only padding, padding\n";
  tail_log += "# no newline at the end";
  ASSERT_GT(tail_log.size(), 64u * 1024);
  auto tail_source = OpenOrDie(dir.Write("tail.clf", tail_log), 0.0);
  ASSERT_NE(tail_source, nullptr);
  EXPECT_NEAR(tail_source->status().duration_s, 2.5, 1e-9);

  std::string no_newline = OdomLine(5.0) + OdomLine(9.0);
  no_newline.pop_back();
  auto no_newline_source = OpenOrDie(dir.Write("no_newline.clf", no_newline), 0.0);
  ASSERT_NE(no_newline_source, nullptr);
  EXPECT_NEAR(no_newline_source->status().duration_s, 4.0, 1e-9);
  no_newline_source->Start(kStart);
  EXPECT_EQ(PollAt(*no_newline_source, milliseconds(0)).size(), 2u);
  EXPECT_EQ(no_newline_source->status().state, StreamState::kFinished);
  EXPECT_DOUBLE_EQ(no_newline_source->status().fraction, 1.0);
}

TEST(CarmenReplayTest, EmptyAndCommentOnlyFilesFinish) {
  ScratchDir dir;
  for (const std::string contents : {"", "# only\n# comments\n"}) {
    auto source = OpenOrDie(dir.Write("empty.clf", contents), 1.0);
    ASSERT_NE(source, nullptr);
    EXPECT_DOUBLE_EQ(source->status().duration_s, 0.0);
    source->Start(kStart);
    EXPECT_TRUE(PollAt(*source, milliseconds(0)).empty());
    EXPECT_EQ(source->status().state, StreamState::kFinished);
    EXPECT_DOUBLE_EQ(source->status().fraction, 1.0);
  }
}

TEST(CarmenReplayTest, OverlongLineFails) {
  ScratchDir dir;
  const std::string path = dir.Write(
      "huge.clf", absl::StrCat(OdomLine(1.0), "# ", std::string(2 * 1024 * 1024, 'x'), "\n"));
  auto source = OpenOrDie(path, 0.0);
  ASSERT_NE(source, nullptr);
  source->Start(kStart);
  EXPECT_EQ(PollAt(*source, milliseconds(0)).size(), 1u);
  EXPECT_EQ(source->status().state, StreamState::kFailed);
  EXPECT_THAT(source->status().error, StartsWith(absl::StrCat(path, ":2: line longer than")));
}

// Writes `first` then, once `go` is set (or after 10 s, so that a reader
// that reads too far fails the test instead of hanging it), `rest`.
void WriteFifo(const std::string& path, const std::string& first, const std::string& rest,
               std::shared_future<void> go) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) return;
  auto write_all = [fd](const std::string& text) {
    size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
      if (n <= 0) return;
      done += static_cast<size_t>(n);
    }
  };
  write_all(first);
  go.wait_for(std::chrono::seconds(10));
  write_all(rest);
  ::close(fd);
}

TEST(CarmenReplayTest, ReplaysFromAFifo) {
  ScratchDir dir;
  const std::string path = dir.Path("log.fifo");
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0) << std::strerror(errno);
  std::promise<void> go;
  std::string rest;
  for (int i = 2; i < 50; ++i) rest += (i % 3 == 0 ? FlaserLine(100.0 + i) : OdomLine(100.0 + i));
  std::thread writer(WriteFifo, path, OdomLine(100.0) + FlaserLine(101.0), rest,
                     go.get_future().share());

  auto source = OpenOrDie(path, 0.0);  // blocks until the writer opens
  if (source == nullptr) {
    go.set_value();
    writer.join();
    FAIL();
  }
  EXPECT_DOUBLE_EQ(source->status().duration_s, 0.0);
  source->Start(kStart);
  // The writer holds back the rest: these polls must not read past the two
  // lines they emit.
  EXPECT_EQ(PollAt(*source, milliseconds(0), 1).size(), 1u);
  EXPECT_EQ(PollAt(*source, milliseconds(0), 1).size(), 1u);
  go.set_value();

  size_t total = 2;
  for (int i = 0; i < 1000 && source->status().state == StreamState::kRunning; ++i) {
    total += PollAt(*source, milliseconds(0), 7).size();
  }
  writer.join();
  const StreamStatus progress = source->status();
  EXPECT_EQ(progress.state, StreamState::kFinished);
  EXPECT_EQ(total, 50u);
  EXPECT_EQ(progress.messages, 50u);
  EXPECT_EQ(progress.laser_scans, 17u);
  EXPECT_DOUBLE_EQ(progress.fraction, 0.0) << "unknown for a FIFO";
  EXPECT_DOUBLE_EQ(progress.duration_s, 0.0);
  EXPECT_DOUBLE_EQ(progress.time_s, 49.0);
}

TEST(CarmenReplayTest, OpenErrorsNameThePath) {
  ScratchDir dir;
  const std::string missing = dir.Path("missing.clf");
  absl::StatusOr<std::unique_ptr<CarmenReplay>> source = CarmenReplay::Open({.path = missing});
  EXPECT_EQ(source.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(source.status().message()), HasSubstr(missing));

  const std::string log = dir.Write("ok.clf", OdomLine(1.0));
  for (const double speed : {-1.0, 1000.5, std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity()}) {
    source = CarmenReplay::Open({.path = log, .speed = speed});
    EXPECT_EQ(source.status().code(), absl::StatusCode::kInvalidArgument) << speed;
    EXPECT_THAT(std::string(source.status().message()), HasSubstr(log));
    EXPECT_THAT(std::string(source.status().message()), HasSubstr("speed"));
  }
  for (const double speed : {0.0, 1000.0}) {
    EXPECT_TRUE(CarmenReplay::Open({.path = log, .speed = speed}).ok()) << speed;
  }

  source = CarmenReplay::Open({.path = dir.Path("")});
  EXPECT_EQ(source.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(source.status().message()), HasSubstr("directory"));
  EXPECT_EQ(CarmenReplay::Open({.path = ""}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(CarmenReplayTest, UnreadableFileIsPermissionDenied) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: file permissions are not enforced";
  ScratchDir dir;
  const std::string path = dir.Write("secret.clf", OdomLine(1.0));
  ASSERT_EQ(::chmod(path.c_str(), 0), 0);
  const absl::StatusOr<std::unique_ptr<CarmenReplay>> source = CarmenReplay::Open({.path = path});
  EXPECT_EQ(source.status().code(), absl::StatusCode::kPermissionDenied);
  EXPECT_THAT(std::string(source.status().message()), HasSubstr(path));
}

// ---------------------------------------------------------------------------
// Real data.

struct RealLog {
  std::string name;
  std::string relative_path;
  uint64_t laser_scans;
  uint64_t odometry_readings;  // ODOM lines + scans carrying odometry
  double duration_s;           // approximate, from SOURCE.txt
};

std::ostream& operator<<(std::ostream& os, const RealLog& log) { return os << log.name; }

class CarmenReplayRealDataTest : public ::testing::TestWithParam<RealLog> {};

TEST_P(CarmenReplayRealDataTest, ReplaysWholeLogAtSpeed0) {
  const RealLog& log = GetParam();
  const char* env = std::getenv("SEEKMAP_DATA");
  const std::filesystem::path data_dir = (env != nullptr && env[0] != '\0')
                                             ? std::filesystem::path(env)
                                             : std::filesystem::path(SEEKMAP_DATA_DEFAULT);
  const std::filesystem::path path = data_dir / log.relative_path;
  if (!std::filesystem::is_regular_file(path)) {
    std::cerr << "\n*** SKIPPED: real data not found at " << path
              << " (set SEEKMAP_DATA to the shared data directory) ***\n\n";
    GTEST_SKIP() << "SKIPPED: real data not found at " << path;
  }
  const auto wall_start = Clock::now();
  auto source = OpenOrDie(path.string(), 0.0);
  ASSERT_NE(source, nullptr);
  EXPECT_NEAR(source->status().duration_s, log.duration_s, 0.1);
  source->Start(kStart);
  std::vector<SensorMessage> out;
  source->Read(kStart, std::numeric_limits<size_t>::max(), &out);
  const double seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
  const StreamStatus progress = source->status();
  std::cout << log.name << ": replayed " << progress.messages << " messages in " << seconds * 1e3
            << " ms\n";
  EXPECT_EQ(progress.state, StreamState::kFinished) << progress.error;
  EXPECT_EQ(progress.laser_scans, log.laser_scans);
  EXPECT_EQ(progress.odometry_readings, log.odometry_readings);
  EXPECT_EQ(progress.skipped, 0u);
  EXPECT_EQ(out.size(), progress.messages);
  EXPECT_DOUBLE_EQ(progress.fraction, 1.0);
  EXPECT_NEAR(progress.time_s, progress.duration_s, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(
    RealLogs, CarmenReplayRealDataTest,
    ::testing::Values(RealLog{"intel", "slam/intel/intel.clf", 13631, 26915 + 13631, 2691.29},
                      RealLog{"fr_clinic", "slam/fr-clinic/fr-clinic_robotlaser.clf", 6917, 6917,
                              4820.16}),
    [](const ::testing::TestParamInfo<RealLog>& info) { return info.param.name; });

}  // namespace
}  // namespace seekmap::drivers
