#include "core/common/names.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace seekmap {
namespace {

using ::testing::HasSubstr;

TEST(NormalizeLabelTest, TrimsSpaces) {
  auto label = NormalizeLabel("name", "  kitchen  ");
  ASSERT_TRUE(label.ok()) << label.status();
  EXPECT_EQ(*label, "kitchen");
}

TEST(NormalizeLabelTest, AcceptsUtf8) {
  EXPECT_TRUE(NormalizeLabel("name", "Küche").ok());
  EXPECT_TRUE(NormalizeLabel("name", "客厅").ok());
  EXPECT_TRUE(NormalizeLabel("name", "living room 2").ok());
}

TEST(NormalizeLabelTest, RejectsEmptyAndBlank) {
  for (const char* bad : {"", " ", "    "}) {
    auto label = NormalizeLabel("name", bad);
    ASSERT_FALSE(label.ok());
    EXPECT_EQ(label.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(label.status().message(), HasSubstr("name: must not be empty"));
  }
}

TEST(NormalizeLabelTest, RejectsTooLong) {
  EXPECT_TRUE(NormalizeLabel("name", std::string(kMaxLabelBytes, 'a')).ok());
  auto label = NormalizeLabel("name", std::string(kMaxLabelBytes + 1, 'a'));
  ASSERT_FALSE(label.ok());
  EXPECT_THAT(label.status().message(), HasSubstr("longer than the limit of 64"));
}

TEST(NormalizeLabelTest, RejectsControlAndBrokenUtf8) {
  for (const std::string& bad : {std::string("a\nb"), std::string("a\tb"), std::string("a\x7f"),
                                 std::string("\xc3"), std::string("\xc3\x28"),
                                 std::string("\xc0\xaf"),          // overlong '/'
                                 std::string("\xed\xa0\x80"),      // surrogate
                                 std::string("\xf4\x90\x80\x80"),  // above U+10FFFF
                                 std::string("\xc2\x85"),          // C1 NEL
                                 std::string("a\0b", 3)}) {
    auto label = NormalizeLabel("new_name", bad);
    EXPECT_FALSE(label.ok()) << "accepted " << testing::PrintToString(bad);
    if (!label.ok()) {
      EXPECT_THAT(std::string(label.status().message()), HasSubstr("new_name:"));
    }
  }
}

TEST(ValidateMapNameTest, AcceptsAndRejects) {
  EXPECT_TRUE(ValidateMapName("name", "flat-2024_v1.0").ok());
  EXPECT_FALSE(ValidateMapName("name", "").ok());
  EXPECT_FALSE(ValidateMapName("name", "-x").ok());
  EXPECT_FALSE(ValidateMapName("name", ".hidden").ok());
  EXPECT_FALSE(ValidateMapName("name", "a/b").ok());
  EXPECT_FALSE(ValidateMapName("name", "a b").ok());
  EXPECT_FALSE(ValidateMapName("name", std::string(65, 'm')).ok());
}

TEST(FoldCaseTest, FoldsAscii) { EXPECT_EQ(FoldCase("KitChen Ü"), "kitchen Ü"); }

}  // namespace
}  // namespace seekmap
