#include "tests/testing/daemon_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "grpcpp/create_channel.h"
#include "gtest/gtest.h"

extern char** environ;

namespace seekmap::testing {
namespace {

std::vector<char*> CStrings(std::vector<std::string>& v) {
  std::vector<char*> out;
  for (auto& s : v) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

}  // namespace

std::string BinaryPath(const std::string& name) {
  const char* dir = std::getenv("SEEKMAP_BIN_DIR");
  return std::string(dir ? dir : "build/bin") + "/" + name;
}

std::string DataDir() {
  if (const char* d = std::getenv("SEEKMAP_DATA")) return d;
#ifdef SEEKMAP_DATA_DEFAULT
  return SEEKMAP_DATA_DEFAULT;
#else
  return "../shared/data";
#endif
}

std::string MakeTempDir(const std::string& prefix) {
  static std::atomic<int> counter{0};
  const auto dir = std::filesystem::path(::testing::TempDir()) /
                   absl::StrCat("seekmap_", prefix, "_", ::getpid(), "_", counter++);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

absl::StatusOr<std::unique_ptr<DaemonProcess>> DaemonProcess::Start(const Options& options) {
  std::unique_ptr<DaemonProcess> d(new DaemonProcess());
  d->stderr_path_ = options.state_dir + ".stderr.log";
  std::vector<std::string> args = {
      BinaryPath("seekmapd"), "--state-dir",   options.state_dir, "--listen",
      "127.0.0.1:0",          "--rest-listen", "127.0.0.1:0"};
  for (const auto& a : options.extra_args) args.push_back(a);
  if (!options.simulator) args.push_back("--no-sim");
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) env.emplace_back(*e);
  for (const auto& e : options.env) env.push_back(e);

  int out[2];
  if (pipe2(out, O_CLOEXEC) != 0) return absl::InternalError("pipe failed");
  const int err_fd =
      ::open(d->stderr_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  auto argv = CStrings(args);
  auto envp = CStrings(env);
  const pid_t pid = fork();
  if (pid < 0) return absl::InternalError("fork failed");
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    if (err_fd >= 0) dup2(err_fd, STDERR_FILENO);
    execve(argv[0], argv.data(), envp.data());
    _exit(127);
  }
  close(out[1]);
  if (err_fd >= 0) close(err_fd);
  d->pid_ = pid;

  // Read stdout until the listening line.
  std::string buffer;
  const auto deadline = std::chrono::steady_clock::now() + options.start_timeout;
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      close(out[0]);
      return absl::DeadlineExceededError(
          absl::StrCat("seekmapd did not start in time; stderr:\n", d->Stderr()));
    }
    pollfd p{out[0], POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
    char chunk[512];
    const ssize_t n = read(out[0], chunk, sizeof chunk);
    if (n <= 0) {
      close(out[0]);
      int status = 0;
      waitpid(pid, &status, 0);
      d->reaped_ = true;
      return absl::UnavailableError(absl::StrCat("seekmapd exited before serving (status ", status,
                                                 "); stderr:\n", d->Stderr()));
    }
    buffer.append(chunk, static_cast<size_t>(n));
    const size_t pos = buffer.find("seekmapd: listening grpc=");
    if (pos != std::string::npos && buffer.find('\n', pos) != std::string::npos) {
      std::istringstream line(buffer.substr(pos));
      std::string a, b, grpc_part, rest_part;
      line >> a >> b >> grpc_part >> rest_part;
      d->grpc_address_ = grpc_part.substr(5);
      const std::string rest = rest_part.substr(5);
      if (rest != "off") d->rest_port_ = std::stoi(rest.substr(rest.rfind(':') + 1));
      break;
    }
  }
  // Keep draining stdout so the child never blocks on a full pipe.
  std::thread([fd = out[0]] {
    char sink[256];
    while (read(fd, sink, sizeof sink) > 0) {
    }
    close(fd);
  }).detach();
  return d;
}

DaemonProcess::~DaemonProcess() { Kill(); }

std::shared_ptr<grpc::Channel> DaemonProcess::Channel() const {
  return grpc::CreateChannel(grpc_address_, grpc::InsecureChannelCredentials());
}

std::string DaemonProcess::Stderr() const {
  std::ifstream in(stderr_path_);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

absl::StatusOr<int> DaemonProcess::SignalAndWait(int signal, std::chrono::milliseconds timeout) {
  if (reaped_) return absl::FailedPreconditionError("already exited");
  kill(pid_, signal);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      reaped_ = true;
      return status;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  Kill();
  return absl::DeadlineExceededError("seekmapd did not exit in time");
}

void DaemonProcess::Kill() {
  if (pid_ <= 0 || reaped_) return;
  kill(pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  reaped_ = true;
}

std::pair<int, std::string> RunCommand(const std::vector<std::string>& argv_in) {
  std::vector<std::string> args = argv_in;
  int out[2];
  if (pipe2(out, O_CLOEXEC) != 0) return {-1, "pipe failed"};
  auto argv = CStrings(args);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    dup2(out[1], STDERR_FILENO);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(out[1]);
  std::string text;
  char chunk[512];
  ssize_t n = 0;
  while ((n = read(out[0], chunk, sizeof chunk)) > 0) text.append(chunk, static_cast<size_t>(n));
  close(out[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return {status, text};
}

}  // namespace seekmap::testing
