// The object search on the simulated flat: after the coverage tour, a cup
// taught from two pictures of the simulated camera (without and with it) is
// searched for in the kitchen, with the pitcher on the counter as a
// distractor. The search must take every planned view and check candidates;
// whether it finds the cup and how many sightings are false is printed
// (docs/search.md: it does not find it yet and sometimes takes background
// for it, the open part of the search). Needs the KO8
// photographs (skips loudly without). About 30 s of wall time: label
// "integration".
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/common/rigid2.h"
#include "daemon/runtime/object_pipeline.h"
#include "daemon/runtime/sim_test_util.h"
#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"

namespace seekmap::runtime {
namespace {

using testing::ObjectsDir;
using testing::Png;

TEST(SearchSimTest, SearchesTheKitchenViewByView) {
  if (!std::filesystem::exists(ObjectsDir() + "/ko8_views")) {
    GTEST_SKIP() << "\n\n*** SKIPPED: KO8 photographs not found under " << ObjectsDir()
                 << " (set SEEKMAP_DATA) ***\n";
  }
  drivers::SimulatorOptions sim;
  sim.speed = 0.0;  // as fast as the lockstep allows
  sim.scene.photos_dir = ObjectsDir();
  sim.scene.objects.push_back({"cup", 1.7, 2.0});              // on the kitchen table
  sim.scene.objects.push_back({"pitcher", 1.0, 0.4, -1, 20});  // on the counter
  std::shared_ptr<drivers::Simulator> simulator;
  auto r = testing::RuntimeAfterTour(sim, &simulator);
  ASSERT_TRUE(r.ok()) << r.status();
  SearchTask* search = (*r)->search();
  ASSERT_NE(search, nullptr);

  // Teach the cup as a user would with the robot's camera: 1 m away, 2x.
  drivers::sim::CameraView teach;
  teach.x_m = 2.7;
  teach.y_m = 2.0;
  teach.z_m = 1.1;
  teach.yaw_rad = M_PI;
  teach.tilt_rad = std::atan2(0.8 - 1.1, 1.0);
  teach.horizontal_fov_rad = 2.0 * std::atan(std::tan(47.5 * M_PI / 360.0) / 2.0);
  const cv::Mat without = simulator->renderer().Render(teach, nullptr, /*hidden_object=*/0);
  const cv::Mat with = simulator->renderer().Render(teach);
  absl::StatusOr<TaughtObject> taught =
      TeachObject("cup", Png(with), Png(without), "", false, SearchTaskOptions().pipeline);
  ASSERT_TRUE(taught.ok()) << taught.status();
  SearchRequest request;
  request.objects.push_back(LoadObject(7, "cup", *taught->model));

  ASSERT_TRUE((*r)->Start().ok());
  // The map frame starts at the robot's true start pose.
  const sensors::Pose2 s0 = simulator->start_pose();
  auto to_map = [&](double wx, double wy) {
    const double c = std::cos(s0.theta), s = std::sin(s0.theta);
    const double dx = wx - s0.x, dy = wy - s0.y;
    return std::pair<double, double>(c * dx + s * dy, -s * dx + c * dy);
  };
  const auto [cup_x, cup_y] = to_map(1.7, 2.0);
  absl::StatusOr<uint64_t> id = absl::UnknownError("not tried");
  const auto started = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - started < std::chrono::minutes(4)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    if (!(*r)->navigator()->status() || simulator->Truth().time_s < 1.0) continue;
    // The kitchen: the room of the graph node nearest to the cup.
    const auto products = (*r)->mapper().products();
    navgraph::NodeId nearest;
    double best = 1e9;
    for (const navgraph::Node& n : products->graph.nodes()) {
      const double d = std::hypot(n.x_m - cup_x, n.y_m - cup_y);
      if (!n.IsDoor() && d < best) {
        best = d;
        nearest = n.id;
      }
    }
    if (!nearest.valid()) continue;
    request.rooms = {products->rooms.RoomOfNode(nearest)};
    auto ticket = search->commands().Post<uint64_t>(
        [request](SearchTask& t) { return t.Start(request, std::chrono::steady_clock::now()); });
    id = Await(ticket, std::chrono::seconds(5), "search");
    if (id.ok()) break;
    if (id.status().code() != absl::StatusCode::kFailedPrecondition) break;
  }
  ASSERT_TRUE(id.ok()) << id.status();
  std::shared_ptr<const SearchStatus> status = search->status();
  for (int i = 0; i < 3000 && status->state == SearchState::kRunning; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    status = search->status();
  }
  std::cout << "search " << SearchStateName(status->state) << " (" << status->message
            << "): " << status->stops_planned << " stops, " << status->views_done << "/"
            << status->views_planned << " views, " << status->candidates_checked
            << " candidates checked, " << status->sightings.size() << " sightings\n";
  for (const Sighting& s : status->sightings) {
    std::cout << "  sighting of " << s.name << " from (" << s.robot_pose.x << ", " << s.robot_pose.y
              << ") bearing " << s.bearing_rad << " range "
              << (s.range_m ? std::to_string(*s.range_m) : std::string("-")) << ", "
              << s.sift_matches << " matches\n";
  }
  // The candidates aimed at the cup (bearing within 0.15 rad): how they were checked.
  for (const CandidateOutcome& c : status->checks) {
    const double to_cup = std::atan2(cup_y - c.robot_pose.y, cup_x - c.robot_pose.x);
    const double off = NormalizeAngle(c.robot_pose.theta + c.ptz.pan_rad - to_cup);
    if (std::abs(off) > 0.15) continue;
    const double cup_range = std::hypot(cup_x - c.robot_pose.x, cup_y - c.robot_pose.y);
    std::cout << "  candidate towards the cup: bearing off " << off << " rad, tilt "
              << c.ptz.tilt_rad << " (cup at " << std::atan2(0.8 - 1.1, cup_range) << "), zoom "
              << c.ptz.zoom << ", laser range "
              << (c.range_m ? std::to_string(*c.range_m) : std::string("-")) << " (cup at "
              << cup_range << "), score " << c.score << (c.recognised ? " recognised" : "") << "\n";
  }
  ASSERT_EQ(status->state, SearchState::kSucceeded) << status->message;
  EXPECT_GT(status->stops_planned, 0);
  EXPECT_EQ(status->views_done, status->views_planned);
  EXPECT_GE(status->candidates_checked, status->views_done) << "candidates in every view";
  // Sightings whose ray passes farther than 0.5 m from the cup are false.
  // Measured, not asserted: the rate is the open part of the search (it
  // varies from run to run with the map; docs/search.md).
  int false_sightings = 0;
  for (const Sighting& s : status->sightings) {
    const double dx = cup_x - s.robot_pose.x, dy = cup_y - s.robot_pose.y;
    const double off = std::abs(-std::sin(s.bearing_rad) * dx + std::cos(s.bearing_rad) * dy);
    if (off > 0.5) ++false_sightings;
  }
  std::cout << false_sightings << " of " << status->sightings.size()
            << " sightings are away from the cup\n";
  for (const FoundObject& found : status->found) {
    std::cout << found.name << " placed at (" << found.position.x_m << ", " << found.position.y_m
              << "), truth (" << cup_x << ", " << cup_y << "): error "
              << std::hypot(found.position.x_m - cup_x, found.position.y_m - cup_y) << " m from "
              << found.sightings << " sightings\n";
  }
  if (status->found.empty()) std::cout << "the cup was not found\n";
  EXPECT_TRUE((*r)->Stop());
}

}  // namespace
}  // namespace seekmap::runtime
