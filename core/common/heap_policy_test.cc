#include "core/common/heap_policy.h"

#include <sys/resource.h>

#include <cstring>
#include <memory>

#include "gtest/gtest.h"

namespace seekmap {
namespace {

// AddressSanitizer brings its own allocator, which ignores mallopt.
#if defined(__SANITIZE_ADDRESS__) || !defined(__GLIBC__)
constexpr bool kGlibcHeap = false;
#else
constexpr bool kGlibcHeap = true;
#endif

long MinorFaults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

// Page faults of allocating, touching and freeing a 4 MiB block 20 times.
long FaultsOfReallocating() {
  constexpr size_t kBytes = size_t{4} << 20;
  const long before = MinorFaults();
  for (int i = 0; i < 20; ++i) {
    std::unique_ptr<char[]> block(new char[kBytes]);
    std::memset(block.get(), i, kBytes);
    // Keep the writes.
    asm volatile("" : : "r"(block.get()) : "memory");
  }
  return MinorFaults() - before;
}

TEST(HeapPolicyTest, FreedBlocksAreReusedWithoutPageFaults) {
  if (!kGlibcHeap) GTEST_SKIP() << "SKIPPED: the heap policy needs glibc's allocator";
  ASSERT_TRUE(ReturnFreedMemory());
  // glibc's default: each block is mapped afresh, 1024 pages of 4 KiB.
  EXPECT_GT(FaultsOfReallocating(), 20 * 1000);
  ASSERT_TRUE(KeepFreedMemory());
  FaultsOfReallocating();  // the first block grows the heap once
  EXPECT_LT(FaultsOfReallocating(), 100);
}

TEST(HeapPolicyTest, RefusesThresholdsGlibcCannotTake) {
  if (!kGlibcHeap) GTEST_SKIP() << "SKIPPED: the heap policy needs glibc's allocator";
  EXPECT_FALSE(KeepFreedMemory(size_t{1} << 40, kDefaultTrimThresholdBytes));
  EXPECT_TRUE(KeepFreedMemory());
}

}  // namespace
}  // namespace seekmap
