#ifndef SEEKMAP_DRIVERS_REPLAY_CARMEN_REPLAY_H_
#define SEEKMAP_DRIVERS_REPLAY_CARMEN_REPLAY_H_

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "core/sensors/sensor_types.h"
#include "drivers/interfaces/sensor_stream.h"

namespace seekmap::drivers {

struct CarmenReplayOptions {
  // A CARMEN log: a regular file, or a FIFO / other non-seekable file.
  std::string path;
  // Log seconds per wall-clock second, in [0, 1000]; 0 = as fast as the
  // consumer takes messages (bounded only by Poll's max_messages).
  double speed = 1.0;
  // false: the first malformed line fails the source (state kFailed).
  // true: malformed lines are counted in skipped_lines and passed over.
  bool skip_malformed = false;
};

// Replays a CARMEN log (see core/sensors/carmen_parser.h for the line
// formats) as a sensor stream, paced by the log's ipc timestamps: the stream
// of the replay's laser and base devices (replay_devices.h), which keeps
// the log's order of scans and odometry.
//
// Reading is lazy: one line at a time through a buffered POSIX reader, with
// one parsed message of look-ahead to know when the next one is due. A
// regular file's log duration is found at Open from its head and its last
// ~64 KiB; progress is bytes consumed / file size. For a FIFO or any other
// non-regular file, duration and fraction stay 0. There, a Poll blocks in
// read(2) at most once, when it has no buffered line at all, until the
// writer supplies data or closes (intended: a dead live feed stalls the
// intake loop and the owner's watchdog sees it); further reads in the same
// Poll happen only when data is already waiting, so a slow writer never
// holds one Poll for long.
//
// Pacing: with t0 the first message's timestamp and `start` the time given
// to Start, a message with timestamp t is due when
// (t - t0) / speed <= now - start. Timestamps may jitter backwards (intel.clf
// interleaves ODOM and FLASER stamps up to 0.9 s out of order): pacing uses
// the running maximum, messages keep their own timestamps. A timestamp more
// than 1 s below that maximum counts as a malformed line.
//
// Status counters: `messages` counts emitted messages; a LaserScan with
// has_poses (FLASER, ROBOTLASERk) counts as one laser scan AND one odometry
// reading, since it carries the robot's odometry pose; ODOM counts as one
// odometry reading; `skipped` counts malformed lines passed over. time_s is
// the paced time of the last emitted message minus t0, duration_s the log's.
//
// Errors after Open (state kFailed, status().error):
// "PATH:LINE: <parser message>" for a malformed line, "PATH:LINE: ..." for
// an I/O error or an over-long line (LINE = the line being read).
// kFinished is entered by the Poll that finds the end of the log.
//
// Thread-safety: not thread-safe; Start, Read and status() belong to one
// thread (the runtime's intake loop, after the controlling thread opened it).
class CarmenReplay final : public SensorStreamInterface {
 public:
  // Opens options.path. Errors name the path: NotFound, PermissionDenied
  // (errno mapped), InvalidArgument for a directory or a speed that is not
  // finite or outside [0, 1000]. Opening a FIFO blocks until a writer opens
  // it (POSIX semantics).
  static absl::StatusOr<std::unique_ptr<CarmenReplay>> Open(const CarmenReplayOptions& options);

  ~CarmenReplay() override;

  // Starts pacing at `now`. Calls after the first are ignored.
  void Start(SteadyTime now);

  // Appends the messages due at `now`, at most max_messages; reads at most
  // the lines for those plus one look-ahead line. Does nothing before Start
  // and once the stream is kFinished or kFailed.
  void Read(SteadyTime now, size_t max_messages, std::vector<sensors::SensorMessage>* out) override;

  StreamStatus status() const override;
  const std::string& path() const { return path_; }

 private:
  enum class ReadResult { kLine, kEndOfFile, kError, kWouldBlock };

  struct Pending {
    sensors::SensorMessage message;
    double pace_time_s = 0.0;  // max(timestamp, timestamps before it)
    uint64_t end_offset = 0;   // file offset just past its line
  };

  CarmenReplay(const CarmenReplayOptions& options, int fd, bool regular_file, uint64_t file_size,
               double log_duration_s);

  // Next line, without its '\n'; the view lives until the next call. On
  // kError, error_ is set.
  ReadResult ReadLine(std::string_view* line);
  // Fills next_ with the next message; false at end of file or on failure
  // (state_ updated).
  bool ReadNextMessage();
  // Handles a malformed line: true to go on (skip mode), false when failed.
  bool Malformed(std::string_view message);
  void Fail(std::string error);

  const std::string path_;
  const double speed_;
  const bool skip_malformed_;
  const int fd_;
  const bool regular_file_;
  const uint64_t file_size_;
  const double log_duration_s_;

  StreamState state_ = StreamState::kIdle;
  std::string error_;
  SteadyTime start_;

  // Reader: bytes [begin_, end_) of buffer_ are read but not yet returned;
  // scan_ >= begin_ is where the search for '\n' resumes.
  std::vector<char> buffer_;
  size_t begin_ = 0;
  size_t scan_ = 0;
  size_t end_ = 0;
  bool eof_ = false;
  // False once this Poll has done a read(2) on a non-regular file.
  bool may_block_ = true;
  uint64_t offset_ = 0;  // file offset just past the last returned line
  uint64_t line_number_ = 0;

  std::optional<Pending> next_;
  bool have_t0_ = false;
  double t0_s_ = 0.0;
  double max_time_s_ = 0.0;  // running maximum of accepted timestamps
  double last_emitted_pace_s_ = 0.0;
  uint64_t bytes_consumed_ = 0;

  uint64_t messages_ = 0;
  uint64_t laser_scans_ = 0;
  uint64_t odometry_readings_ = 0;
  uint64_t skipped_lines_ = 0;
};

}  // namespace seekmap::drivers

#endif  // SEEKMAP_DRIVERS_REPLAY_CARMEN_REPLAY_H_
