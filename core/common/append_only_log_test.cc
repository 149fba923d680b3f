#include "core/common/append_only_log.h"

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "gtest/gtest.h"

namespace seekmap {
namespace {

using Log = AppendOnlyLog<std::string, 4>;

TEST(AppendOnlyLogTest, AppendsAcrossChunksAndViewsKeepTheirPrefix) {
  Log log;
  for (int i = 0; i < 6; ++i) log.push_back(std::to_string(i));
  const Log::View six = log.Snapshot();
  for (int i = 6; i < 11; ++i) log.push_back(std::to_string(i));
  ASSERT_EQ(six.size(), 6u);
  ASSERT_EQ(log.size(), 11u);
  for (size_t i = 0; i < six.size(); ++i) EXPECT_EQ(six[i], std::to_string(i));
  EXPECT_EQ(six.back(), "5");
  EXPECT_EQ(log.back(), "10");
  int n = 0;
  for (const std::string& s : log.Snapshot()) EXPECT_EQ(s, std::to_string(n++));
  EXPECT_EQ(n, 11);
  log.clear();
  EXPECT_TRUE(log.empty());
  EXPECT_EQ(six[3], "3");  // the view outlives the log's chunks
}

TEST(AppendOnlyLogTest, CopiesAppendIndependently) {
  Log a;
  for (int i = 0; i < 5; ++i) a.push_back(std::to_string(i));  // last chunk half full
  Log b = a;
  const Log::View before = a.Snapshot();
  a.push_back("a5");
  b.push_back("b5");
  b.push_back("b6");
  ASSERT_EQ(a.size(), 6u);
  ASSERT_EQ(b.size(), 7u);
  EXPECT_EQ(a[5], "a5");
  EXPECT_EQ(b[5], "b5");
  EXPECT_EQ(b[6], "b6");
  EXPECT_EQ(before.size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(a[i], std::to_string(i));
    EXPECT_EQ(b[i], std::to_string(i));
  }
  Log c = std::move(b);
  EXPECT_EQ(c.size(), 7u);
  EXPECT_TRUE(b.empty());  // NOLINT(bugprone-use-after-move): moved-from is empty
}

// One writer appends and publishes views; a reader checks every view it
// gets. Run under the sanitizer build (ASan) this also checks that readers
// never touch memory the writer is constructing.
TEST(AppendOnlyLogTest, ReaderSeesConsistentPrefixesWhileTheWriterAppends) {
  AppendOnlyLog<std::pair<int, std::string>, 64> log;
  std::atomic<std::shared_ptr<const decltype(log)::View>> published{
      std::make_shared<const decltype(log)::View>()};
  std::atomic<bool> done{false};
  std::thread reader([&] {
    size_t last = 0;
    while (!done.load()) {
      const auto view = published.load();
      ASSERT_GE(view->size(), last);
      last = view->size();
      for (size_t i = 0; i < view->size(); ++i) {
        ASSERT_EQ((*view)[i].first, static_cast<int>(i));
        ASSERT_EQ((*view)[i].second, std::to_string(i));
      }
    }
  });
  for (int i = 0; i < 5000; ++i) {
    log.push_back({i, std::to_string(i)});
    if (i % 7 == 0) published.store(std::make_shared<const decltype(log)::View>(log.Snapshot()));
  }
  done.store(true);
  reader.join();
  EXPECT_EQ(log.size(), 5000u);
}

}  // namespace
}  // namespace seekmap
