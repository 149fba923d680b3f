#include "daemon/service/validate.h"

#include <cmath>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap::service {
namespace {

using ::testing::HasSubstr;

std::string Error(const absl::Status& s) { return std::string(s.message()); }

TEST(ValidateTest, EveryErrorNamesItsField) {
  v1::StreamPoseRequest pose;
  pose.set_rate_hz(70);
  EXPECT_THAT(Error(Validate(pose)), HasSubstr("rate_hz: must be in 0..50, got 70"));
  pose.set_rate_hz(std::nan(""));
  EXPECT_THAT(Error(Validate(pose)), HasSubstr("rate_hz"));

  std::string name;
  v1::LabelRoomRequest label;
  label.set_name("kitchen");
  EXPECT_THAT(Error(Validate(label, &name)), HasSubstr("room_id: must be set"));
  label.set_current_room(true);
  label.set_room_id(3);
  EXPECT_THAT(Error(Validate(label, &name)), HasSubstr("room_id: must be 0"));
  label.set_room_id(0);
  label.set_name("  Kitchen ");
  ASSERT_TRUE(Validate(label, &name).ok());
  EXPECT_EQ(name, "Kitchen");
  label.set_name("");
  EXPECT_THAT(Error(Validate(label, &name)), HasSubstr("name:"));

  v1::GetObjectRequest get;
  EXPECT_THAT(Error(Validate(get)), HasSubstr("object_id, name: set exactly one"));
  get.set_object_id(1);
  get.set_name("cup");
  EXPECT_FALSE(Validate(get).ok());

  v1::GetTrajectoryRequest trajectory;
  trajectory.set_stride(10001);
  EXPECT_THAT(Error(Validate(trajectory)), HasSubstr("stride: must be in 0..10000"));

  v1::LoadMapRequest load;
  load.set_name("../etc");
  EXPECT_THAT(Error(Validate(load)), HasSubstr("name"));
  load.set_name("kitchen");
  load.mutable_initial_pose()->set_x_m(INFINITY);
  EXPECT_THAT(Error(Validate(load)), HasSubstr("initial_pose: must be finite"));

  v1::GetMapRequest map;
  map.set_format(static_cast<v1::MapImageFormat>(99));
  EXPECT_THAT(Error(Validate(map)), HasSubstr("format: unknown value 99"));
  v1::SaveMapRequest save;
  EXPECT_TRUE(Validate(save).ok()) << "empty name: the active map";
}

}  // namespace
}  // namespace seekmap::service
