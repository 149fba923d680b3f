#include "drivers/replay/carmen_replay.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>
#include <system_error>
#include <utility>
#include <variant>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/sensors/carmen_parser.h"

namespace seekmap::drivers {
namespace {

using sensors::LaserScan;
using sensors::SensorMessage;

constexpr double kMaxSpeed = 1000.0;
// Larger backward steps of the timestamps are malformed lines.
constexpr double kMaxBackwardsS = 1.0;
// Wall-clock slack of the due test, so that a message exactly at its due
// time is not held back by rounding.
constexpr double kPacingSlackS = 1e-9;
constexpr size_t kReadBufferBytes = 64 * 1024;
// A longer line fails the source (a CARMEN line is ~1-20 KiB).
constexpr size_t kMaxLineBytes = 1024 * 1024;
// Open reads this much of the head and of the tail of a regular file to find
// the first and last timestamps, growing 4x up to the maximum when a chunk
// holds no message.
constexpr size_t kScanChunkBytes = 64 * 1024;
constexpr size_t kMaxScanBytes = 4 * 1024 * 1024;

absl::string_view Absl(std::string_view s) { return absl::string_view(s.data(), s.size()); }

double Timestamp(const SensorMessage& message) {
  return std::visit([](const auto& m) { return m.timestamp_s; }, message);
}

const std::string& TimestampText(const SensorMessage& message) {
  return std::visit([](const auto& m) -> const std::string& { return m.timestamp_text; }, message);
}

std::string ErrnoText(int error_number) { return std::generic_category().message(error_number); }

// Reads up to `length` bytes at `offset` into `out` (fewer at end of file).
bool PreadAll(int fd, uint64_t offset, size_t length, std::string* out) {
  out->resize(length);
  size_t done = 0;
  while (done < length) {
    const ssize_t n =
        ::pread(fd, out->data() + done, length - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    if (n == 0) break;
    done += static_cast<size_t>(n);
  }
  out->resize(done);
  return true;
}

// Timestamp of the first parseable message in the file's head.
std::optional<double> FirstTimestamp(int fd, uint64_t file_size) {
  std::string chunk;
  for (size_t length = kScanChunkBytes;; length *= 4) {
    const bool whole_file = length >= file_size;
    if (!PreadAll(fd, 0, static_cast<size_t>(std::min<uint64_t>(length, file_size)), &chunk)) {
      return std::nullopt;
    }
    size_t begin = 0;
    while (begin < chunk.size()) {
      size_t newline = chunk.find('\n', begin);
      if (newline == std::string::npos) {
        if (!whole_file) break;  // cut line: read more
        newline = chunk.size();
      }
      const auto parsed =
          sensors::ParseCarmenLine(std::string_view(chunk).substr(begin, newline - begin));
      if (parsed.ok() && parsed->has_value()) return Timestamp(**parsed);
      begin = newline + 1;
    }
    if (whole_file || length >= kMaxScanBytes) return std::nullopt;
  }
}

// Largest timestamp of the parseable messages in the file's tail (the
// maximum, not the last line's, because stamps jitter).
std::optional<double> LastTimestamp(int fd, uint64_t file_size) {
  std::string chunk;
  for (size_t length = kScanChunkBytes;; length *= 4) {
    const uint64_t read_length = std::min<uint64_t>(length, file_size);
    const uint64_t offset = file_size - read_length;
    if (!PreadAll(fd, offset, static_cast<size_t>(read_length), &chunk)) return std::nullopt;
    size_t begin = 0;
    if (offset > 0) {  // drop the cut first line
      const size_t newline = chunk.find('\n');
      begin = newline == std::string::npos ? chunk.size() : newline + 1;
    }
    std::optional<double> last;
    while (begin < chunk.size()) {
      size_t newline = chunk.find('\n', begin);
      if (newline == std::string::npos) newline = chunk.size();
      const auto parsed =
          sensors::ParseCarmenLine(std::string_view(chunk).substr(begin, newline - begin));
      if (parsed.ok() && parsed->has_value()) {
        const double t = Timestamp(**parsed);
        last = last.has_value() ? std::max(*last, t) : t;
      }
      begin = newline + 1;
    }
    if (last.has_value() || offset == 0 || length >= kMaxScanBytes) return last;
  }
}

}  // namespace

absl::StatusOr<std::unique_ptr<CarmenReplay>> CarmenReplay::Open(
    const CarmenReplayOptions& options) {
  const std::string& path = options.path;
  if (path.empty()) return absl::InvalidArgumentError("replay: empty log path");
  if (!std::isfinite(options.speed) || options.speed < 0.0 || options.speed > kMaxSpeed) {
    return absl::InvalidArgumentError(absl::StrCat("replay of ", path, ": speed ", options.speed,
                                                   " is not in [0, ", kMaxSpeed, "]"));
  }
  int fd = -1;
  do {
    fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) {
    const int error_number = errno;
    return absl::ErrnoToStatus(error_number, absl::StrCat("cannot open replay log ", path));
  }
  struct stat info;
  if (::fstat(fd, &info) != 0) {
    const int error_number = errno;
    ::close(fd);
    return absl::ErrnoToStatus(error_number, absl::StrCat("cannot stat replay log ", path));
  }
  if (S_ISDIR(info.st_mode)) {
    ::close(fd);
    return absl::InvalidArgumentError(absl::StrCat("replay log ", path, " is a directory"));
  }
  const bool regular_file = S_ISREG(info.st_mode);
  const uint64_t file_size = regular_file ? static_cast<uint64_t>(info.st_size) : 0;
  double log_duration_s = 0.0;
  if (regular_file && file_size > 0) {
    const std::optional<double> first = FirstTimestamp(fd, file_size);
    const std::optional<double> last =
        first.has_value() ? LastTimestamp(fd, file_size) : std::optional<double>();
    if (first.has_value() && last.has_value()) log_duration_s = std::max(0.0, *last - *first);
  }
  return std::unique_ptr<CarmenReplay>(
      new CarmenReplay(options, fd, regular_file, file_size, log_duration_s));
}

CarmenReplay::CarmenReplay(const CarmenReplayOptions& options, int fd, bool regular_file,
                           uint64_t file_size, double log_duration_s)
    : path_(options.path),
      speed_(options.speed),
      skip_malformed_(options.skip_malformed),
      fd_(fd),
      regular_file_(regular_file),
      file_size_(file_size),
      log_duration_s_(log_duration_s),
      buffer_(kReadBufferBytes) {}

CarmenReplay::~CarmenReplay() { ::close(fd_); }

void CarmenReplay::Start(SteadyTime now) {
  if (state_ != StreamState::kIdle) return;
  start_ = now;
  state_ = StreamState::kRunning;
}

void CarmenReplay::Read(SteadyTime now, size_t max_messages,
                        std::vector<sensors::SensorMessage>* out) {
  if (state_ != StreamState::kRunning || out == nullptr) return;
  may_block_ = true;
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  for (size_t emitted = 0; emitted < max_messages; ++emitted) {
    if (!next_.has_value() && !ReadNextMessage()) return;
    if (speed_ > 0.0 && (next_->pace_time_s - t0_s_) / speed_ > elapsed_s + kPacingSlackS) return;
    if (const auto* scan = std::get_if<LaserScan>(&next_->message)) {
      ++laser_scans_;
      if (scan->has_poses) ++odometry_readings_;
    } else {
      ++odometry_readings_;
    }
    ++messages_;
    last_emitted_pace_s_ = next_->pace_time_s;
    bytes_consumed_ = next_->end_offset;
    out->push_back(std::move(next_->message));
    next_.reset();
  }
}

StreamStatus CarmenReplay::status() const {
  StreamStatus status;
  status.description = path_;
  status.state = state_;
  if (regular_file_) {
    if (file_size_ > 0) {
      status.fraction =
          std::min(1.0, static_cast<double>(bytes_consumed_) / static_cast<double>(file_size_));
    } else if (state_ == StreamState::kFinished) {
      status.fraction = 1.0;
    }
  }
  status.messages = messages_;
  status.laser_scans = laser_scans_;
  status.odometry_readings = odometry_readings_;
  status.skipped = skipped_lines_;
  status.speed = speed_;
  status.time_s = messages_ > 0 ? last_emitted_pace_s_ - t0_s_ : 0.0;
  status.duration_s = log_duration_s_;
  status.error = error_;
  return status;
}

CarmenReplay::ReadResult CarmenReplay::ReadLine(std::string_view* line) {
  while (true) {
    if (scan_ < end_) {
      const void* newline = std::memchr(buffer_.data() + scan_, '\n', end_ - scan_);
      if (newline != nullptr) {
        const size_t position =
            static_cast<size_t>(static_cast<const char*>(newline) - buffer_.data());
        *line = std::string_view(buffer_.data() + begin_, position - begin_);
        offset_ += position + 1 - begin_;
        begin_ = scan_ = position + 1;
        return ReadResult::kLine;
      }
      scan_ = end_;
    }
    if (eof_) {
      if (begin_ == end_) return ReadResult::kEndOfFile;
      // Last line without '\n'.
      *line = std::string_view(buffer_.data() + begin_, end_ - begin_);
      offset_ += end_ - begin_;
      begin_ = scan_ = end_;
      return ReadResult::kLine;
    }
    if (begin_ > 0) {
      std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
      end_ -= begin_;
      scan_ -= begin_;
      begin_ = 0;
    }
    if (end_ == buffer_.size()) {
      if (buffer_.size() >= kMaxLineBytes) {
        Fail(absl::StrCat(path_, ":", line_number_ + 1, ": line longer than ", kMaxLineBytes,
                          " bytes"));
        return ReadResult::kError;
      }
      buffer_.resize(std::min(2 * buffer_.size(), kMaxLineBytes));
    }
    if (!regular_file_) {
      if (!may_block_) {
        pollfd ready{fd_, POLLIN, 0};
        if (::poll(&ready, 1, 0) <= 0) return ReadResult::kWouldBlock;
      }
      may_block_ = false;
    }
    ssize_t n = 0;
    do {
      n = ::read(fd_, buffer_.data() + end_, buffer_.size() - end_);
    } while (n < 0 && errno == EINTR);
    if (n < 0) {
      const int error_number = errno;
      Fail(absl::StrCat(path_, ":", line_number_ + 1, ": read failed: ", ErrnoText(error_number)));
      return ReadResult::kError;
    }
    if (n == 0) {
      eof_ = true;
    } else {
      end_ += static_cast<size_t>(n);
    }
  }
}

bool CarmenReplay::ReadNextMessage() {
  while (true) {
    std::string_view line;
    switch (ReadLine(&line)) {
      case ReadResult::kEndOfFile:
        state_ = StreamState::kFinished;
        bytes_consumed_ = offset_;
        return false;
      case ReadResult::kError:
      case ReadResult::kWouldBlock:
        return false;
      case ReadResult::kLine:
        break;
    }
    ++line_number_;
    absl::StatusOr<std::optional<SensorMessage>> parsed = sensors::ParseCarmenLine(line);
    if (!parsed.ok()) {
      if (Malformed(std::string_view(parsed.status().message().data(),
                                     parsed.status().message().size()))) {
        continue;
      }
      return false;
    }
    if (!parsed->has_value()) continue;
    const double t = Timestamp(**parsed);
    if (!have_t0_) {
      have_t0_ = true;
      t0_s_ = t;
      max_time_s_ = t;
    } else if (t < max_time_s_ - kMaxBackwardsS) {
      const std::string message = absl::StrFormat(
          "timestamp %s goes %.6f s backwards (more than %g s) from %.6f seen before",
          TimestampText(**parsed), max_time_s_ - t, kMaxBackwardsS, max_time_s_);
      if (Malformed(message)) continue;
      return false;
    }
    max_time_s_ = std::max(max_time_s_, t);
    next_.emplace(Pending{std::move(**parsed), max_time_s_, offset_});
    return true;
  }
}

bool CarmenReplay::Malformed(std::string_view message) {
  if (skip_malformed_) {
    ++skipped_lines_;
    return true;
  }
  Fail(absl::StrCat(path_, ":", line_number_, ": ", Absl(message)));
  return false;
}

void CarmenReplay::Fail(std::string error) {
  state_ = StreamState::kFailed;
  error_ = std::move(error);
  next_.reset();
}

}  // namespace seekmap::drivers
