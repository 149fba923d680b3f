// systemd notification protocol, tested without systemd: the test binds the
// AF_UNIX datagram socket that NOTIFY_SOCKET names and reads what the real
// seekmapd sends. The sensor-intake loop is made to stall for real: the
// daemon replays a FIFO, and when the test stops writing, the loop blocks in
// read(2) like a driver waiting on a dead device.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <thread>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/daemon_process.h"

namespace seekmap {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path) : path_(path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
    unlink(path.c_str());
    ok_ = fd_ >= 0 && bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  }
  ~NotifySocket() {
    if (fd_ >= 0) close(fd_);
    unlink(path_.c_str());
  }
  bool ok() const { return ok_; }

  struct Counts {
    int ready = 0;
    int watchdog = 0;
    int stopping = 0;
    std::string last_status;
  };
  // Reads datagrams for `duration`.
  Counts Read(std::chrono::milliseconds duration) {
    Counts c;
    const auto end = Clock::now() + duration;
    while (Clock::now() < end) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, static_cast<int>(std::max<int64_t>(1, left.count()))) <= 0) continue;
      char buf[4096];
      const ssize_t n = recv(fd_, buf, sizeof buf - 1, 0);
      if (n <= 0) continue;
      const std::string msg(buf, static_cast<size_t>(n));
      if (msg.find("READY=1") != std::string::npos) ++c.ready;
      if (msg.find("WATCHDOG=1") != std::string::npos) ++c.watchdog;
      if (msg.find("STOPPING=1") != std::string::npos) ++c.stopping;
      if (const size_t s = msg.find("STATUS="); s != std::string::npos) {
        c.last_status = msg.substr(s + 7, msg.find('\n', s) - s - 7);
      }
    }
    return c;
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool ok_ = false;
};

// Writes one ODOM line every 20 ms while `feeding` is set.
class FifoFeeder {
 public:
  explicit FifoFeeder(int fd) : fd_(fd), thread_([this] { Run(); }) {}
  ~FifoFeeder() {
    done_ = true;
    thread_.join();
  }
  void set_feeding(bool on) { feeding_ = on; }

 private:
  void Run() {
    double t = 1000.0;
    while (!done_) {
      if (feeding_) {
        t += 0.02;
        const std::string line = "ODOM 1.0 2.0 0.5 0.1 0.0 0.0 " + std::to_string(t) + " host " +
                                 std::to_string(t) + "\n";
        if (write(fd_, line.data(), line.size()) < 0) return;
      }
      std::this_thread::sleep_for(20ms);
    }
  }
  int fd_;
  std::atomic<bool> feeding_{true};
  std::atomic<bool> done_{false};
  std::thread thread_;
};

TEST(NotifyTest, ReadyWatchdogWhileHealthyAndSilenceWhileALoopStalls) {
  const std::string dir = testing::MakeTempDir("notify");
  NotifySocket notify(dir + "/notify.sock");
  ASSERT_TRUE(notify.ok());
  const std::string fifo = dir + "/live.clf";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  // O_RDWR: opening never blocks, and the daemon's reader never sees EOF.
  const int fifo_fd = open(fifo.c_str(), O_RDWR | O_CLOEXEC);
  ASSERT_GE(fifo_fd, 0);
  FifoFeeder feeder(fifo_fd);

  const std::string conf = dir + "/seekmapd.conf";
  std::ofstream(conf) << "loops { stall_timeout_ms: 500 }\n";
  testing::DaemonProcess::Options options;
  options.state_dir = dir + "/state";
  options.extra_args = {"--config", conf, "--replay", fifo, "--replay-speed", "0"};
  // Watchdog 400 ms: the daemon must ping every 200 ms.
  options.env = {"NOTIFY_SOCKET=" + dir + "/notify.sock", "WATCHDOG_USEC=400000"};
  auto daemon = testing::DaemonProcess::Start(options);
  ASSERT_TRUE(daemon.ok()) << daemon.status();

  // Healthy: READY once, then regular pings.
  auto healthy = notify.Read(2000ms);
  EXPECT_EQ(healthy.ready, 1);
  EXPECT_GE(healthy.watchdog, 6) << "expected a ping about every 200 ms";
  EXPECT_THAT(healthy.last_status, ::testing::HasSubstr("serving"));

  // Stall the intake loop: no more data, so it blocks in read().
  feeder.set_feeding(false);
  (void)notify.Read(900ms);  // stall timeout (500 ms) plus one tick
  auto stalled = notify.Read(1500ms);
  EXPECT_EQ(stalled.watchdog, 0) << "pings must stop while a loop is stalled";
  EXPECT_THAT(stalled.last_status, ::testing::HasSubstr("UNHEALTHY"));
  EXPECT_THAT(stalled.last_status, ::testing::HasSubstr("sensor_intake"));

  // Data flows again: the loop recovers and the pings come back.
  feeder.set_feeding(true);
  (void)notify.Read(500ms);
  auto recovered = notify.Read(1500ms);
  EXPECT_GE(recovered.watchdog, 4);

  // Stall again, then SIGTERM: the stuck loop must not keep the daemon from
  // exiting 0 within 5 s, and STOPPING=1 is sent.
  feeder.set_feeding(false);
  (void)notify.Read(300ms);
  const auto t0 = Clock::now();
  auto status = (*daemon)->SignalAndWait(SIGTERM, 5s);
  const auto took = Clock::now() - t0;
  ASSERT_TRUE(status.ok()) << status.status() << "\n" << (*daemon)->Stderr();
  EXPECT_TRUE(WIFEXITED(*status));
  EXPECT_EQ(WEXITSTATUS(*status), 0);
  EXPECT_LT(took, 5s);
  auto stopping = notify.Read(100ms);
  EXPECT_EQ(stopping.stopping, 1);
  close(fifo_fd);
}

TEST(NotifyTest, NoNotifySocketMeansNoNotifications) {
  // Without NOTIFY_SOCKET the daemon runs normally (sd_notify is a no-op).
  const std::string dir = testing::MakeTempDir("nonotify");
  testing::DaemonProcess::Options options;
  options.state_dir = dir;
  auto daemon = testing::DaemonProcess::Start(options);
  ASSERT_TRUE(daemon.ok()) << daemon.status();
  auto status = (*daemon)->SignalAndWait(SIGTERM, 5s);
  ASSERT_TRUE(status.ok()) << status.status() << "\n" << (*daemon)->Stderr();
  EXPECT_EQ(WEXITSTATUS(*status), 0);
}

}  // namespace
}  // namespace seekmap
