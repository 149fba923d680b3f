#ifndef SEEKMAP_TOOLS_EVAL_SPAWNED_DAEMON_H_
#define SEEKMAP_TOOLS_EVAL_SPAWNED_DAEMON_H_

#include <sys/types.h>

#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"

namespace seekmap::eval {

// seekmapd as a child process: its own process group (a terminal's Ctrl-C
// reaches only seekmap-eval, which then stops the daemon in order) and
// PR_SET_PDEATHSIG (it gets SIGTERM should seekmap-eval die first). Its
// stdout is read for the listening line and then drained; its stderr goes
// to a log in the temporary state directory, shown when it fails.
class SpawnedDaemon {
 public:
  // Starts `binary` (empty: the seekmapd next to this executable) on
  // 127.0.0.1 port 0 with a fresh temporary state directory and
  // `extra_args`, and waits (up to 15 s, or until `stop_requested`) for its
  // listening line.
  static absl::StatusOr<std::unique_ptr<SpawnedDaemon>> Start(
      const std::string& binary, const std::vector<std::string>& extra_args,
      const std::function<bool()>& stop_requested);
  SpawnedDaemon(const SpawnedDaemon&) = delete;
  SpawnedDaemon& operator=(const SpawnedDaemon&) = delete;
  // Stop() unless done.
  ~SpawnedDaemon() { Stop(); }

  const std::string& grpc_address() const { return grpc_address_; }
  pid_t pid() const { return pid_; }
  const std::string& state_dir() const { return state_dir_; }

  // SIGTERM, up to 5 s for the exit, then SIGKILL; then
  // removes the state directory. Returns how the daemon ended, for the
  // report; on an unclean end also prints the tail of its stderr.
  std::string Stop();

 private:
  SpawnedDaemon() = default;
  std::string StderrTail() const;

  pid_t pid_ = -1;
  bool reaped_ = false;
  std::string state_dir_;
  std::string stderr_path_;
  std::string grpc_address_;
  std::string exit_description_;
  std::thread stdout_drainer_;
};

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_SPAWNED_DAEMON_H_
