#include "tools/eval/spawned_daemon.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string_view>
#include <system_error>

#include "absl/strings/str_cat.h"

extern char** environ;  // NOLINT(readability-redundant-declaration): POSIX, for execve.

namespace seekmap::eval {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::chrono::seconds kDaemonStartTimeout{15};
constexpr std::chrono::seconds kDaemonStopTimeout{5};
constexpr char kListeningPrefix[] = "seekmapd: listening grpc=";

// errno as text (std::strerror is not thread-safe).
std::string ErrnoText() { return std::error_code(errno, std::generic_category()).message(); }

// The directory of this executable (/proc/self/exe).
absl::StatusOr<std::filesystem::path> OwnDirectory() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return absl::InternalError(absl::StrCat("cannot read /proc/self/exe: ", ec.message()));
  return exe.parent_path();
}

absl::StatusOr<std::string> MakeTempDir() {
  const char* tmpdir = std::getenv("TMPDIR");  // NOLINT(concurrency-mt-unsafe): no threads yet.
  std::string pattern = absl::StrCat((tmpdir != nullptr && *tmpdir != '\0') ? tmpdir : "/tmp",
                                     "/seekmap-eval-XXXXXX");
  if (mkdtemp(pattern.data()) == nullptr) {
    return absl::InternalError(absl::StrCat("mkdtemp ", pattern, ": ", ErrnoText()));
  }
  return pattern;
}

std::vector<char*> CStrings(std::vector<std::string>& strings) {
  std::vector<char*> out;
  out.reserve(strings.size() + 1);
  for (std::string& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

}  // namespace

absl::StatusOr<std::unique_ptr<SpawnedDaemon>> SpawnedDaemon::Start(
    const std::string& daemon_binary, const std::vector<std::string>& extra_args,
    const std::function<bool()>& stop_requested) {
  std::string binary = daemon_binary;
  if (binary.empty()) {
    auto dir = OwnDirectory();
    if (!dir.ok()) return dir.status();
    binary = (*dir / "seekmapd").string();
  }
  if (access(binary.c_str(), X_OK) != 0) {
    return absl::NotFoundError(absl::StrCat(binary, ": not found or not executable (", ErrnoText(),
                                            "); build the seekmapd target"));
  }
  auto temp = MakeTempDir();
  if (!temp.ok()) return temp.status();

  std::unique_ptr<SpawnedDaemon> d(new SpawnedDaemon());
  d->state_dir_ = *temp;
  d->stderr_path_ = d->state_dir_ + "/seekmapd.stderr.log";

  std::vector<std::string> args = {binary,        "--state-dir",   d->state_dir_, "--listen",
                                   "127.0.0.1:0", "--rest-listen", "127.0.0.1:0"};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  // Our environment minus systemd's notification variables: the child must
  // not report readiness on behalf of whatever runs seekmap-eval.
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view entry(*e);
    if (entry.starts_with("NOTIFY_SOCKET=") || entry.starts_with("WATCHDOG_PID=") ||
        entry.starts_with("WATCHDOG_USEC=")) {
      continue;
    }
    env.emplace_back(entry);
  }
  auto argv = CStrings(args);
  auto envp = CStrings(env);

  std::array<int, 2> out = {-1, -1};
  if (pipe2(out.data(), O_CLOEXEC) != 0) {
    return absl::InternalError(absl::StrCat("pipe: ", ErrnoText()));
  }
  const int err_fd = open(d->stderr_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int null_fd = open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    close(out[0]);
    close(out[1]);
    if (err_fd >= 0) close(err_fd);
    if (null_fd >= 0) close(null_fd);
    return absl::InternalError(absl::StrCat("fork: ", ErrnoText()));
  }
  if (pid == 0) {
    // Child: async-signal-safe calls only until execve.
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);  // The parent died before prctl.
    if (null_fd >= 0) dup2(null_fd, STDIN_FILENO);
    dup2(out[1], STDOUT_FILENO);
    if (err_fd >= 0) dup2(err_fd, STDERR_FILENO);
    execve(argv[0], argv.data(), envp.data());
    _exit(127);
  }
  close(out[1]);
  if (err_fd >= 0) close(err_fd);
  if (null_fd >= 0) close(null_fd);
  d->pid_ = pid;

  // Read stdout up to the end of the listening line.
  std::string buffer;
  const auto deadline = Clock::now() + kDaemonStartTimeout;
  while (true) {
    const size_t pos = buffer.find(kListeningPrefix);
    if (pos != std::string::npos && buffer.find('\n', pos) != std::string::npos) {
      // "seekmapd: listening grpc=ADDR rest=ADDR"
      const size_t begin = pos + std::strlen(kListeningPrefix);
      const size_t end = buffer.find_first_of(" \n", begin);
      d->grpc_address_ = buffer.substr(begin, end - begin);
      break;
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0 || stop_requested()) {
      close(out[0]);
      const std::string why = stop_requested() ? "interrupted" : "timed out";
      d->Stop();
      return absl::DeadlineExceededError(absl::StrCat("seekmapd did not start (", why, ")"));
    }
    pollfd p{out[0], POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(std::min<int64_t>(left.count(), 100))) <= 0) continue;
    std::array<char, 512> chunk{};
    const ssize_t n = read(out[0], chunk.data(), chunk.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      close(out[0]);
      d->Stop();
      return absl::UnavailableError(
          absl::StrCat("seekmapd exited before serving (", d->exit_description_, ")"));
    }
    buffer.append(chunk.data(), static_cast<size_t>(n));
  }
  // Keep draining stdout so the daemon never blocks on a full pipe; ends at
  // EOF, i.e. when the daemon has exited.
  d->stdout_drainer_ = std::thread([fd = out[0]] {
    std::array<char, 256> sink{};
    while (true) {
      const ssize_t n = read(fd, sink.data(), sink.size());
      if (n > 0 || (n < 0 && errno == EINTR)) continue;
      break;
    }
    close(fd);
  });
  return d;
}

std::string SpawnedDaemon::StderrTail() const {
  std::ifstream in(stderr_path_);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  constexpr size_t kTail = 20;
  std::string tail;
  for (size_t i = lines.size() > kTail ? lines.size() - kTail : 0; i < lines.size(); ++i) {
    absl::StrAppend(&tail, "  | ", lines[i], "\n");
  }
  return tail;
}

std::string SpawnedDaemon::Stop() {
  if (pid_ > 0 && !reaped_) {
    int status = 0;
    bool exited = waitpid(pid_, &status, WNOHANG) == pid_;
    bool killed = false;
    if (!exited) {
      kill(pid_, SIGTERM);
      const auto deadline = Clock::now() + kDaemonStopTimeout;
      while (!exited && Clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        exited = waitpid(pid_, &status, WNOHANG) == pid_;
      }
      if (!exited) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        killed = true;
      }
    }
    reaped_ = true;
    bool clean = false;
    if (killed) {
      exit_description_ =
          absl::StrCat("did not stop within ", kDaemonStopTimeout.count(), " s of SIGTERM; killed");
    } else if (WIFEXITED(status)) {
      clean = WEXITSTATUS(status) == 0;
      exit_description_ = absl::StrCat("exit status ", WEXITSTATUS(status));
    } else if (WIFSIGNALED(status)) {
      exit_description_ = absl::StrCat("killed by signal ", WTERMSIG(status));
    }
    if (!clean) {
      std::cerr << "load: seekmapd (pid " << pid_ << ") " << exit_description_
                << "; its stderr ends:\n"
                << StderrTail();
    }
  }
  if (stdout_drainer_.joinable()) stdout_drainer_.join();
  if (!state_dir_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(state_dir_, ec);
    if (ec) std::cerr << "load: cannot remove " << state_dir_ << ": " << ec.message() << "\n";
    state_dir_.clear();
  }
  return exit_description_;
}

}  // namespace seekmap::eval
