#include "daemon/service/search_service.h"

#include "gtest/gtest.h"

namespace seekmap::service {
namespace {

TEST(WhereSentenceTest, RoomPlaceAndAgeInPlainWords) {
  EXPECT_EQ(WhereSentence("cup", "kitchen", 3, "table", 0.43, 300, false),
            "The cup is in the kitchen, about 0.4 m from the table; I saw it 5 minutes ago.");
  EXPECT_EQ(WhereSentence("cup", "", 3, "", 0, 1, false),
            "The cup is in room 3; I saw it just now.");
  EXPECT_EQ(WhereSentence("rice", "", 0, "", 0, 61, false),
            "The rice is in no room I know; I saw it 61 seconds ago.");
  EXPECT_EQ(WhereSentence("cup", "office", 5, "", 0, 3 * 3600, false),
            "The cup is in the office; I saw it 3 hours ago.");
  EXPECT_EQ(WhereSentence("cup", "office", 5, "", 0, 86400 * 2, true),
            "I last saw the cup in the office 2 days ago, but it was not there when I looked "
            "again.");
  EXPECT_EQ(WhereSentence("cup", "office", 5, "", 0, 60 * 60, false),
            "The cup is in the office; I saw it 60 minutes ago.");
}

}  // namespace
}  // namespace seekmap::service
