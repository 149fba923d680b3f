#include "daemon/config.h"

#include <filesystem>
#include <fstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::daemon {
namespace {

using ::testing::HasSubstr;

std::string Message(const absl::Status& s) { return std::string(s.message()); }

TEST(ConfigTest, EmptyConfigGivesDocumentedDefaults) {
  auto c = ParseConfig("", "test.conf", {});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->listen(), "127.0.0.1:50051");
  EXPECT_EQ(c->rest_listen(), "127.0.0.1:8080");
  EXPECT_EQ(c->state_dir(), "/var/lib/seekmap");
  EXPECT_EQ(c->max_request_bytes(), 16u << 20);
  EXPECT_EQ(c->loops().sensor_intake_period_ms(), 10u);
  EXPECT_EQ(c->loops().mapping_period_ms(), 50u);
  EXPECT_EQ(c->loops().stall_timeout_ms(), 1000u);
  EXPECT_EQ(c->replay().speed(), 1.0);
  EXPECT_EQ(c->shutdown_grace_ms(), 3000u);
}

TEST(ConfigTest, SimulatorIsTheDefaultSource) {
  auto c = ParseConfig("", "test.conf", {});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_TRUE(c->sim().enabled());
  EXPECT_EQ(c->sim().floor_plan(), "");
  EXPECT_EQ(c->sim().floor_plan_resolution_m(), 0.05);
  EXPECT_EQ(c->sim().speed(), 1.0);
  EXPECT_EQ(c->sim().seed(), 1u);
}

TEST(ConfigTest, SimulatorFlagsAndErrors) {
  FlagOverrides flags;
  flags.sim_enabled = false;
  flags.sim_speed = 4.0;
  auto c = ParseConfig("sim { floor_plan: \"plan.png\" }\n", "test.conf", flags);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_FALSE(c->sim().enabled());
  EXPECT_EQ(c->sim().speed(), 4.0);
  EXPECT_EQ(c->sim().floor_plan(), "plan.png");

  auto bad = ParseConfig("\nsim {\n  floor_plan_resolution_m: 0\n}\n", "my.conf", {});
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(Message(bad.status()), HasSubstr("my.conf:3: sim.floor_plan_resolution_m"));
  FlagOverrides fast;
  fast.sim_speed = -1.0;
  auto bad_flag = ParseConfig("", "my.conf", fast);
  ASSERT_FALSE(bad_flag.ok());
  EXPECT_THAT(Message(bad_flag.status()), HasSubstr("--sim-speed"));
}

TEST(ConfigTest, ParsesValues) {
  auto c = ParseConfig(R"(
    listen: "0.0.0.0:6000"
    rest_listen: "off"
    loops { mapping_period_ms: 20 }
    replay { file: "x.clf" speed: 0 }
  )",
                       "test.conf", {});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->listen(), "0.0.0.0:6000");
  EXPECT_EQ(c->rest_listen(), "off");
  EXPECT_EQ(c->loops().mapping_period_ms(), 20u);
  EXPECT_EQ(c->replay().speed(), 0.0);  // explicit 0 kept, not defaulted
}

TEST(ConfigTest, SyntaxErrorNamesFileLineAndColumn) {
  auto c = ParseConfig("listen: \"a:1\"\n\nloops { mapping_period_ms: -3 }\n", "my.conf", {});
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(Message(c.status()), HasSubstr("my.conf:3:"));
}

TEST(ConfigTest, UnknownFieldIsAnError) {
  auto c = ParseConfig("lisen: \"x\"\n", "my.conf", {});
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(Message(c.status()), HasSubstr("my.conf:1:"));
  EXPECT_THAT(Message(c.status()), HasSubstr("lisen"));
}

TEST(ConfigTest, RangeErrorNamesLineAndNestedField) {
  auto c =
      ParseConfig("listen: \"127.0.0.1:1\"\nloops {\n  mapping_period_ms: 0\n}\n", "my.conf", {});
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(Message(c.status()), "my.conf:3: loops.mapping_period_ms: must be in 1..10000, got 0");
}

TEST(ConfigTest, StallTimeoutMustCoverTwoPeriods) {
  auto c = ParseConfig("loops { mapping_period_ms: 800 stall_timeout_ms: 1000 }", "my.conf", {});
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(Message(c.status()), HasSubstr("loops.stall_timeout_ms"));
  EXPECT_THAT(Message(c.status()), HasSubstr("my.conf:1"));
}

TEST(ConfigTest, BadAddresses) {
  for (const char* bad : {"localhost", ":80", "host:99999", "host:http", "unix:"}) {
    auto c = ParseConfig(std::string("listen: \"") + bad + "\"", "a.conf", {});
    EXPECT_FALSE(c.ok()) << bad;
    if (!c.ok()) {
      EXPECT_THAT(Message(c.status()), HasSubstr("a.conf:1: listen:")) << bad;
    }
  }
  EXPECT_TRUE(ParseConfig("listen: \"unix:/run/seekmap.sock\"", "a.conf", {}).ok());
  EXPECT_TRUE(ParseConfig("listen: \"[::1]:0\"", "a.conf", {}).ok());
}

TEST(ConfigTest, FlagsOverrideFileAndErrorsNameTheFlag) {
  FlagOverrides flags;
  flags.listen = "127.0.0.1:0";
  flags.replay_speed = 10;
  auto c = ParseConfig("listen: \"127.0.0.1:7\"\n", "a.conf", flags);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->listen(), "127.0.0.1:0");
  EXPECT_EQ(c->replay().speed(), 10.0);
  flags.replay_speed = -1;
  c = ParseConfig("", "a.conf", flags);
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(Message(c.status()), HasSubstr("--replay-speed: must be in 0..1000"));
}

TEST(ConfigTest, LoadConfigFileHandling) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "config_test_dir";
  std::filesystem::create_directories(dir);
  EXPECT_TRUE(LoadConfig((dir / "missing.conf").string(), false, {}).ok());
  auto missing = LoadConfig((dir / "missing.conf").string(), true, {});
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(Message(missing.status()), HasSubstr("missing.conf"));
  std::ofstream((dir / "good.conf").string()) << "rest_threads: 2\n";
  auto good = LoadConfig((dir / "good.conf").string(), true, {});
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(good->rest_threads(), 2u);
}

TEST(ConfigTest, DefaultConfigTextRoundTrips) {
  auto c = ParseConfig(DefaultConfigText(), "defaults", {});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->listen(), "127.0.0.1:50051");
}

}  // namespace
}  // namespace seekmap::daemon
