#include "core/navgraph/door_detector.h"

#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "core/navgraph/scan_test_util.h"
#include "gtest/gtest.h"

namespace seekmap::navgraph {
namespace {

using testing::AddBox;
using testing::Scan;
using testing::Segment;

// A wall along y in [0, 0.1] with a doorway of `width` centred at x = 0.
std::vector<Segment> WallWithDoor(double width) {
  std::vector<Segment> walls;
  AddBox(&walls, -5.0, 0.0, -width / 2, 0.1);
  AddBox(&walls, width / 2, 0.0, 5.0, 0.1);
  return walls;
}

// Drives straight from `from` to `to` (heading along the motion), 4 cm per
// scan; returns the doors seen.
std::vector<DoorObservation> Drive(DoorDetector* detector, const std::vector<Segment>& walls,
                                   Eigen::Vector2d from, Eigen::Vector2d to) {
  std::vector<DoorObservation> doors;
  testing::DriveStraight(from, to, [&](const Rigid2& pose) {
    if (auto door = detector->AddScan(pose, Scan(walls, pose))) doors.push_back(*door);
  });
  return doors;
}

TEST(MeasureOpeningTest, WidthOfTheDoorwayTheLaserStandsIn) {
  const std::vector<Segment> walls = WallWithDoor(0.9);
  const Rigid2 in_door{0.1, 0.05, M_PI / 2};
  std::optional<Opening> o = MeasureOpening(Scan(walls, in_door), DoorDetectorOptions());
  ASSERT_TRUE(o.has_value());
  EXPECT_NEAR(o->width_m, 0.9, 0.03);
  // Entering at 10 degrees off the door's normal: the true width, not the
  // width along the laser's y axis. (At steeper angles the far jamb is
  // behind the 180 degree field of view once the laser is in the doorway;
  // the detector then measures on the approach.)
  const Rigid2 slanted{0.0, -0.1, M_PI / 2 - 0.17};
  o = MeasureOpening(Scan(walls, slanted), DoorDetectorOptions());
  ASSERT_TRUE(o.has_value());
  EXPECT_NEAR(o->width_m, 0.9, 0.02);
  // Far from the wall: no opening.
  EXPECT_FALSE(MeasureOpening(Scan(walls, {0.0, -1.5, M_PI / 2}), DoorDetectorOptions()));
}

TEST(DoorDetectorTest, DoorWhenPassingThrough) {
  DoorDetector detector{DoorDetectorOptions()};
  const std::vector<DoorObservation> doors =
      Drive(&detector, WallWithDoor(0.9), {0.05, -2.0}, {0.05, 2.0});
  ASSERT_EQ(doors.size(), 1u);
  EXPECT_NEAR(doors[0].centre.x(), 0.0, 0.1);
  EXPECT_NEAR(doors[0].centre.y(), 0.05, 0.1);
  EXPECT_NEAR(doors[0].jambs.width_m(), 0.9, 0.05);
  EXPECT_GT(doors[0].direction.y(), 0.9);  // the way the robot went
}

TEST(DoorDetectorTest, NoDoorForWideOpeningsCorridorsOrTurningBack) {
  {
    DoorDetector detector{DoorDetectorOptions()};
    EXPECT_TRUE(Drive(&detector, WallWithDoor(2.0), {0.0, -2.0}, {0.0, 2.0}).empty());
  }
  {
    // A 0.9 m wide, 4 m long corridor.
    std::vector<Segment> walls;
    AddBox(&walls, -3.0, -0.55, 3.0, -0.45);
    AddBox(&walls, -3.0, 0.45, 3.0, 0.55);
    DoorDetector detector{DoorDetectorOptions()};
    EXPECT_TRUE(Drive(&detector, walls, {-4.0, 0.0}, {4.0, 0.0}).empty());
  }
  {
    // Into the doorway and back out.
    DoorDetector detector{DoorDetectorOptions()};
    const std::vector<Segment> walls = WallWithDoor(0.9);
    std::vector<DoorObservation> doors = Drive(&detector, walls, {0.0, -1.5}, {0.0, 0.0});
    const std::vector<DoorObservation> back = Drive(&detector, walls, {0.0, 0.0}, {0.0, -1.5});
    doors.insert(doors.end(), back.begin(), back.end());
    EXPECT_TRUE(doors.empty());
  }
}

TEST(DoorDetectorOptionsTest, Validate) {
  DoorDetectorOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.min_door_width_m = 0;
  EXPECT_NE(std::string(o.Validate().message()).find("door.min_door_width_m"), std::string::npos);
}

}  // namespace
}  // namespace seekmap::navgraph
