#include "daemon/runtime/periodic_loop.h"

#include <atomic>
#include <chrono>
#include <thread>

#include "gtest/gtest.h"

namespace seekmap::runtime {
namespace {

using namespace std::chrono_literals;

// These tests check behaviour (cycles happen, overruns are counted, stalls
// turn the loop unhealthy), not speed: bounds are loose on purpose.

TEST(PeriodicLoopTest, RunsCyclesAndReportsStats) {
  std::atomic<int> n{0};
  PeriodicLoop loop("t", 2ms, [&] { ++n; });
  loop.Start(0);
  while (n.load() < 5) std::this_thread::sleep_for(1ms);
  const auto s = loop.Stats(std::chrono::steady_clock::now(), 1s);
  loop.Stop();
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.period, 2ms);
  EXPECT_GE(s.cycles, 4u);
  EXPECT_TRUE(s.healthy);
  const auto after = loop.Stats(std::chrono::steady_clock::now(), 1s);
  EXPECT_FALSE(after.healthy) << "a stopped loop is not healthy";
}

TEST(PeriodicLoopTest, CountsDeadlineMissesOfOverrunningCycles) {
  std::atomic<int> n{0};
  PeriodicLoop loop("slow", 1ms, [&] {
    if (++n % 2 == 0) std::this_thread::sleep_for(5ms);
  });
  loop.Start(0);
  while (n.load() < 10) std::this_thread::sleep_for(1ms);
  loop.Stop();
  const auto s = loop.Stats(std::chrono::steady_clock::now(), 1s);
  EXPECT_GE(s.deadline_misses, 4u);
  EXPECT_GE(s.max_latency_us, 5000u);
}

TEST(PeriodicLoopTest, StalledLoopTurnsUnhealthy) {
  std::atomic<bool> stall{false};
  std::atomic<bool> release{false};
  PeriodicLoop loop("stall", 1ms, [&] {
    if (stall.load()) {
      while (!release.load()) std::this_thread::sleep_for(1ms);
    }
  });
  loop.Start(0);
  std::this_thread::sleep_for(10ms);
  EXPECT_TRUE(loop.Stats(std::chrono::steady_clock::now(), 50ms).healthy);
  stall = true;
  std::this_thread::sleep_for(120ms);
  EXPECT_FALSE(loop.Stats(std::chrono::steady_clock::now(), 50ms).healthy);
  release = true;
  std::this_thread::sleep_for(20ms);
  EXPECT_TRUE(loop.Stats(std::chrono::steady_clock::now(), 50ms).healthy);
  loop.Stop();
}

TEST(PeriodicLoopTest, RefusedRealtimePriorityIsReportedNotFatal) {
  std::atomic<int> n{0};
  PeriodicLoop loop("rt", 1ms, [&] { ++n; });
  std::string error;
  loop.Start(10, &error);
  while (n.load() < 3) std::this_thread::sleep_for(1ms);
  loop.Stop();
  // As root with CAP_SYS_NICE this succeeds; otherwise it must say why.
  if (!error.empty()) {
    EXPECT_NE(error.find("SCHED_FIFO"), std::string::npos);
  }
}

}  // namespace
}  // namespace seekmap::runtime
