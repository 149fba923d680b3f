#include "daemon/config/source_factory.h"

#include "daemon/config/config.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::config {
namespace {

using ::testing::HasSubstr;

absl::StatusOr<Source> SourceOf(const std::string& text, const FlagOverrides& flags = {}) {
  auto config = ParseConfig(text, "test.conf", flags);
  if (!config.ok()) return config.status();
  return CreateSource(*config);
}

TEST(SourceFactoryTest, TheDefaultIsTheSimulatorWithItsTour) {
  auto s = SourceOf("");
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->devices.kind, "sim");
  EXPECT_EQ(s->devices.Devices().size(), 4u);
  ASSERT_EQ(s->tasks.size(), 1u);
  EXPECT_EQ(s->tasks[0]->name(), "coverage_tour");
  EXPECT_THAT(s->summary, HasSubstr("the built-in flat at 1x"));
}

TEST(SourceFactoryTest, ReplayNoneAndRobot) {
  FlagOverrides replay;
  replay.replay_file = "/tmp/log.clf";
  auto r = SourceOf("", replay);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->devices.kind, "replay");
  EXPECT_EQ(r->devices.Devices().size(), 2u);
  EXPECT_TRUE(r->tasks.empty());
  FlagOverrides none;
  none.no_sim = true;
  auto n = SourceOf("", none);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(n->devices.kind, "none");
  EXPECT_TRUE(n->devices.Devices().empty());
  auto robot = SourceOf("robot { laser { port: \"/dev/a\" } base { port: \"/dev/b\" } }");
  EXPECT_EQ(robot.status().code(), absl::StatusCode::kUnimplemented);
  EXPECT_THAT(std::string(robot.status().message()), HasSubstr("robot:"));
}

}  // namespace
}  // namespace seekmap::config
