#ifndef SEEKMAP_TESTS_TESTING_DAEMON_PROCESS_H_
#define SEEKMAP_TESTS_TESTING_DAEMON_PROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "grpcpp/channel.h"

namespace seekmap::testing {

// Path of a built binary (SEEKMAP_BIN_DIR, set by ctest, else ./build/bin).
std::string BinaryPath(const std::string& name);
// Real-data root: $SEEKMAP_DATA, else the build's default (../shared/data).
std::string DataDir();
// A fresh empty directory under the test temp dir.
std::string MakeTempDir(const std::string& prefix);

// The real seekmapd binary started as a child process on loopback port 0
// (gRPC and REST), with its own state directory. Start waits for the
// "seekmapd: listening grpc=... rest=..." line. The child's stderr goes to
// `stderr_path()`, so failing tests can show it.
class DaemonProcess {
 public:
  struct Options {
    std::string state_dir;  // required
    std::vector<std::string> extra_args;
    // Run the built-in simulator as the source (seekmapd's default). Off by
    // default here (--no-sim) so tests that don't need sensor data don't pay
    // for it; ignored when extra_args give --replay.
    bool simulator = false;
    // Extra environment, "NAME=value".
    std::vector<std::string> env;
    std::chrono::milliseconds start_timeout{15000};
  };

  static absl::StatusOr<std::unique_ptr<DaemonProcess>> Start(const Options& options);
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;
  // Kills the child (SIGKILL) if still running.
  ~DaemonProcess();

  const std::string& grpc_address() const { return grpc_address_; }
  int rest_port() const { return rest_port_; }
  pid_t pid() const { return pid_; }
  std::shared_ptr<grpc::Channel> Channel() const;
  const std::string& stderr_path() const { return stderr_path_; }
  std::string Stderr() const;

  // Sends `signal` and waits up to `timeout` for the exit. Returns the exit
  // status as from waitpid, or DeadlineExceeded (the child is then killed).
  absl::StatusOr<int> SignalAndWait(int signal, std::chrono::milliseconds timeout);
  // SIGKILL and reap.
  void Kill();

 private:
  DaemonProcess() = default;
  pid_t pid_ = -1;
  bool reaped_ = false;
  std::string grpc_address_;
  int rest_port_ = 0;
  std::string stderr_path_;
};

// Runs a binary to completion; returns {exit status (waitpid), stdout+stderr}.
std::pair<int, std::string> RunCommand(const std::vector<std::string>& argv);

}  // namespace seekmap::testing

#endif  // SEEKMAP_TESTS_TESTING_DAEMON_PROCESS_H_
