#include "daemon/config/config.h"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/convert/config.h"
#include "drivers/sim/simulator.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::config {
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
  EXPECT_EQ(c->loops().tasks_period_ms(), 10u);
  EXPECT_EQ(c->shutdown_grace_ms(), 3000u);
}

TEST(ConfigTest, SimulatorIsTheDefaultSource) {
  auto c = ParseConfig("", "test.conf", {});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source_case(), v1::DaemonConfig::kSim);
  EXPECT_EQ(c->sim().floor_plan(), "");
  EXPECT_EQ(c->sim().driver_period_s(), 0.1);
  EXPECT_EQ(c->sim().floor_plan_resolution_m(), 0.05);
  EXPECT_EQ(c->sim().speed(), 1.0);
  EXPECT_EQ(c->sim().seed(), 1u);
}

TEST(ConfigTest, SimulatorFlagsAndErrors) {
  FlagOverrides flags;
  flags.sim_speed = 4.0;
  auto c = ParseConfig("sim { floor_plan: \"plan.png\" }\n", "test.conf", flags);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->sim().speed(), 4.0);
  EXPECT_EQ(c->sim().floor_plan(), "plan.png");
  // The simulator's flags with another source are refused, naming the flag.
  flags.no_sim = true;
  auto none = ParseConfig("", "test.conf", flags);
  ASSERT_FALSE(none.ok());
  EXPECT_THAT(Message(none.status()), HasSubstr("--sim-speed: the sensor source is not"));
  // The field `enabled` is gone: `none {}` says it.
  auto old = ParseConfig("sim { enabled: false }\n", "old.conf", {});
  ASSERT_FALSE(old.ok());
  EXPECT_THAT(Message(old.status()), HasSubstr("old.conf:1"));

  auto bad = ParseConfig("\nsim {\n  floor_plan_resolution_m: 0\n}\n", "my.conf", {});
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(Message(bad.status()), HasSubstr("my.conf:3: sim.floor_plan_resolution_m"));
  FlagOverrides fast;
  fast.sim_speed = -1.0;
  auto bad_flag = ParseConfig("", "my.conf", fast);
  ASSERT_FALSE(bad_flag.ok());
  EXPECT_THAT(Message(bad_flag.status()), HasSubstr("--sim-speed"));

  // The camera's scene: the simulator's defaults and checks.
  EXPECT_EQ(c->sim().scene().textures(), drivers::SimSceneOptions().textures);
  EXPECT_EQ(c->sim().scene().photos_dir(), "");
  auto scene = ParseConfig(
      "sim {\n  scene {\n    photos_dir: \"/data/objects\"\n    objects { name: \"cup\" x_m: 1.7 "
      "y_m: 2 }\n  }\n}\n",
      "my.conf", {});
  ASSERT_TRUE(scene.ok()) << scene.status();
  const drivers::SimulatorOptions options = convert::ToSimulatorOptions(scene->sim());
  ASSERT_EQ(options.scene.objects.size(), 1u);
  EXPECT_EQ(options.scene.objects[0].name, "cup");
  EXPECT_LT(options.scene.objects[0].z_m, 0.0) << "on the furniture under it";
  auto no_photos =
      ParseConfig("sim {\n  scene {\n    objects { name: \"cup\" }\n  }\n}\n", "my.conf", {});
  ASSERT_FALSE(no_photos.ok());
  EXPECT_THAT(
      Message(no_photos.status()),
      HasSubstr("my.conf:2: sim.scene: sim.scene.objects[0]: objects need scene.photos_dir"));
  FlagOverrides photos;
  photos.sim_photos = "/data/objects";
  auto flagged = ParseConfig("", "my.conf", photos);
  ASSERT_TRUE(flagged.ok()) << flagged.status();
  EXPECT_EQ(flagged->sim().scene().photos_dir(), "/data/objects");
  auto not_sim = ParseConfig("none {}\n", "my.conf", photos);
  ASSERT_FALSE(not_sim.ok());
  EXPECT_THAT(Message(not_sim.status()), HasSubstr("--sim-photos"));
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
  flags.replay_file = "log.clf";
  flags.replay_speed = 10;
  flags.no_sim = true;  // --replay wins
  auto c = ParseConfig("listen: \"127.0.0.1:7\"\n", "a.conf", flags);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->listen(), "127.0.0.1:0");
  EXPECT_EQ(c->source_case(), v1::DaemonConfig::kReplay);
  EXPECT_EQ(c->replay().file(), "log.clf");
  EXPECT_EQ(c->replay().speed(), 10.0);
  flags.replay_speed = -1;
  c = ParseConfig("", "a.conf", flags);
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(Message(c.status()), HasSubstr("--replay-speed: must be in 0..1000"));
  // --replay-speed without a replay names the flag.
  FlagOverrides speed_only;
  speed_only.replay_speed = 2;
  c = ParseConfig("", "a.conf", speed_only);
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(Message(c.status()), HasSubstr("--replay-speed: needs a replay"));
  // --no-sim alone: no source.
  FlagOverrides no_sim;
  no_sim.no_sim = true;
  c = ParseConfig("", "a.conf", no_sim);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->source_case(), v1::DaemonConfig::kNone);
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
  const std::string text = DefaultConfigText();
  auto c = ParseConfig(text, "defaults", {});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->listen(), "127.0.0.1:50051");
  // It shows the components' defaults, which parse back to the same values.
  EXPECT_THAT(text, HasSubstr("sampling_ratio: 0.1"));
  EXPECT_THAT(text, HasSubstr("hit_probability: 0.6"));
  EXPECT_THAT(text, HasSubstr("node_spacing_m: 2"));
  EXPECT_THAT(text, HasSubstr("descriptors: \"6d+9d\""));
  const ComponentOptions defaults = ComponentOptionsOf(*ParseConfig("", "empty", {}));
  const ComponentOptions printed = ComponentOptionsOf(*c);
  EXPECT_EQ(printed.mapping.sampling_ratio, defaults.mapping.sampling_ratio);
  EXPECT_EQ(printed.localizer.relocalization_matcher.angular_search_window_rad,
            defaults.localizer.relocalization_matcher.angular_search_window_rad);
  EXPECT_EQ(printed.detector.rfch.kmeans.alpha, 2.0);
}

TEST(ConfigTest, NavigatorAndSearchBlocksAreSetAndChecked) {
  auto c = ParseConfig(
      "navigator { follower { max_speed_mps: 0.3 robot_radius_m: 0.45 } stall_timeout_ms: 9000 }\n"
      "search { schedule { pans: 5 } detection_zoom: 1.5 check { scales: [1, 1.4] score: 0.7 } }\n"
      "detector { detect_threads: 1 }\n",
      "nav.conf", {});
  ASSERT_TRUE(c.ok()) << c.status();
  const ComponentOptions o = ComponentOptionsOf(*c);
  EXPECT_EQ(o.navigator.follower.max_speed_mps, 0.3);
  EXPECT_EQ(o.navigator.follower.robot_radius_m, 0.45);
  EXPECT_EQ(o.navigator.stall_timeout, std::chrono::milliseconds(9000));
  EXPECT_EQ(o.navigator.follower.stop_distance_m, navigation::FollowerOptions().stop_distance_m);
  EXPECT_EQ(o.search.schedule.pans, 5);
  EXPECT_EQ(o.search.detection_zoom, 1.5);
  EXPECT_EQ(o.search.schedule.headings, 2) << "unset: the default";
  EXPECT_EQ(o.search.check.scales, (std::vector<double>{1.0, 1.4}));
  EXPECT_EQ(o.search.check.score, 0.7);
  EXPECT_EQ(o.search.check.shape_weight, runtime::CandidateCheckOptions().shape_weight);
  EXPECT_EQ(o.search.pipeline.detect_threads, 1) << "the search detects with the detector block";
  const std::string printed = EffectiveConfigText(*c);
  EXPECT_THAT(printed, HasSubstr("detection_zoom: 1.5"));
  auto bad = ParseConfig("\nsearch {\n  detection_zoom: 0.5\n}\n", "nav.conf", {});
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(Message(bad.status()), HasSubstr("nav.conf:3: search.detection_zoom"));
  auto scales = ParseConfig("search {\n  check {\n    scales: [1, 9]\n  }\n}\n", "nav.conf", {});
  ASSERT_FALSE(scales.ok());
  EXPECT_THAT(Message(scales.status()), HasSubstr("nav.conf:3: search.check.scales"));
  auto slow = ParseConfig("navigator {\n  follower { max_speed_mps: 0 }\n}\n", "nav.conf", {});
  ASSERT_FALSE(slow.ok());
  EXPECT_THAT(Message(slow.status()), HasSubstr("navigator.follower.max_speed_mps"));
}

TEST(ConfigTest, ComponentOptionsAreSetFromTheFileAndCheckedWithLineAndField) {
  auto c = ParseConfig(
      "mapping {\n  sampling_ratio: 0.3\n  local { submaps { num_range_data: 60 } }\n}\n"
      "navgraph { node_spacing_m: 3 }\n"
      "detector { detect_threads: 1 rfch { kmeans { num_clusters: 40 } } }\n",
      "opt.conf", {});
  ASSERT_TRUE(c.ok()) << c.status();
  const ComponentOptions o = ComponentOptionsOf(*c);
  EXPECT_EQ(o.mapping.sampling_ratio, 0.3);
  EXPECT_EQ(o.mapping.local.submaps.num_range_data, 60);
  EXPECT_EQ(o.mapping.local.submaps.inserter.hit_probability, 0.6) << "unset: the default";
  EXPECT_EQ(o.navgraph.node_spacing_m, 3.0);
  EXPECT_EQ(o.detector.detect_threads, 1);
  EXPECT_EQ(o.detector.rfch.kmeans.num_clusters, 40);
  // The localizer follows the mapping block where it is not set itself.
  auto follows = ParseConfig(
      "mapping { local { range_data { max_range_m: 20 } } }\n"
      "localizer { min_tracking_score: 0.6 }\n",
      "opt.conf", {});
  ASSERT_TRUE(follows.ok()) << follows.status();
  const ComponentOptions f = ComponentOptionsOf(*follows);
  EXPECT_EQ(f.localizer.range_data.max_range_m, 20.0);
  EXPECT_EQ(f.localizer.min_tracking_score, 0.6);

  auto bad = ParseConfig("loops { mapping_period_ms: 50 }\nmapping {\n  sampling_ratio: 2\n}\n",
                         "opt.conf", {});
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(Message(bad.status()), HasSubstr("opt.conf:3: mapping.sampling_ratio: must be in"));
  auto nested = ParseConfig("mapping {\n  local {\n    submaps { resolution_m: -1 }\n  }\n}\n",
                            "opt.conf", {});
  ASSERT_FALSE(nested.ok());
  EXPECT_THAT(Message(nested.status()),
              HasSubstr("opt.conf:3: mapping.local.submaps.resolution_m"));
  auto door = ParseConfig("navgraph { door { max_door_width_m: -1 } }\n", "opt.conf", {});
  ASSERT_FALSE(door.ok());
  EXPECT_THAT(Message(door.status()), HasSubstr("opt.conf:1: navgraph.door."));
  auto threads = ParseConfig("detector {\n detect_threads: 0\n}\n", "opt.conf", {});
  ASSERT_FALSE(threads.ok());
  EXPECT_THAT(Message(threads.status()), HasSubstr("opt.conf:2: detector.detect_threads"));
  auto descriptors = ParseConfig("detector { descriptors: \"6d+nope\" }\n", "opt.conf", {});
  ASSERT_FALSE(descriptors.ok());
  EXPECT_THAT(Message(descriptors.status()), HasSubstr("detector.descriptors"));
}

TEST(ConfigTest, RobotSourceIsValidatedDeviceByDevice) {
  auto c = ParseConfig(
      "robot {\n  laser { port: \"/dev/ttyUSB0\" }\n  base { port: \"/dev/ttyS0\" }\n}\n",
      "robot.conf", {});
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->robot().laser().baud(), 38400u);
  EXPECT_EQ(c->robot().laser().variant(), "180/1");
  EXPECT_EQ(c->robot().base().command_timeout_ms(), 500u);
  EXPECT_EQ(c->robot().camera().device(), "/dev/video0");
  auto no_port = ParseConfig("robot {\n  base { port: \"/dev/ttyS0\" }\n}\n", "robot.conf", {});
  ASSERT_FALSE(no_port.ok());
  EXPECT_THAT(Message(no_port.status()), HasSubstr("robot.laser.port: is required"));
  auto baud = ParseConfig(
      "robot {\n  laser {\n    port: \"/dev/ttyUSB0\"\n    baud: 1234\n  }\n"
      "  base { port: \"/dev/ttyS0\" }\n}\n",
      "robot.conf", {});
  ASSERT_FALSE(baud.ok());
  EXPECT_THAT(Message(baud.status()), HasSubstr("robot.conf:4: robot.laser.baud"));
}

// systemd/seekmapd.conf.example parses, and so does each block it shows
// commented out (one at a time, uncommented).
TEST(ConfigTest, TheExampleConfigAndItsCommentedBlocksAreValid) {
  const char* env = std::getenv("SEEKMAP_SOURCE_DIR");
  const std::string source_dir = env != nullptr ? env : SEEKMAP_SOURCE_DIR_DEFAULT;
  std::ifstream in(source_dir + "/systemd/seekmapd.conf.example");
  ASSERT_TRUE(in.good());
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  auto c = ParseConfig(text, "seekmapd.conf.example", {});
  ASSERT_TRUE(c.ok()) << c.status();
  // A block starts at a line "# name {" and ends where its braces balance.
  std::vector<std::string> blocks;
  std::string block;
  int depth = 0;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("# ", 0) != 0) continue;
    const std::string body = line.substr(2);
    if (depth == 0) {
      const size_t brace = body.find(" {");
      const bool starts = brace != std::string::npos && brace > 0 &&
                          body.find_first_not_of("abcdefghijklmnopqrstuvwxyz_") == brace;
      if (!starts) continue;
    }
    block += body + "\n";
    for (char ch : body) depth += ch == '{' ? 1 : ch == '}' ? -1 : 0;
    if (depth == 0) {
      blocks.push_back(block);
      block.clear();
    }
  }
  EXPECT_GE(blocks.size(), 5u) << "replay, sim, robot, none and a mapping example";
  for (const std::string& b : blocks) {
    auto parsed = ParseConfig(b, "block", {});
    EXPECT_TRUE(parsed.ok()) << b << parsed.status();
  }
}

}  // namespace
}  // namespace seekmap::config
