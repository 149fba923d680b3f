#include "core/common/heap_policy.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <climits>

namespace seekmap {
namespace {

bool SetThresholds(size_t mmap_threshold_bytes, size_t trim_threshold_bytes) {
#if defined(__GLIBC__)
  if (mmap_threshold_bytes > static_cast<size_t>(INT_MAX) ||
      trim_threshold_bytes > static_cast<size_t>(INT_MAX)) {
    return false;
  }
  // Both: setting either one switches off glibc's adaptive thresholds.
  return mallopt(M_MMAP_THRESHOLD, static_cast<int>(mmap_threshold_bytes)) == 1 &&
         mallopt(M_TRIM_THRESHOLD, static_cast<int>(trim_threshold_bytes)) == 1;
#else
  (void)mmap_threshold_bytes;
  (void)trim_threshold_bytes;
  return false;
#endif
}

}  // namespace

bool KeepFreedMemory(size_t mmap_threshold_bytes, size_t trim_threshold_bytes) {
  return SetThresholds(mmap_threshold_bytes, trim_threshold_bytes);
}

bool ReturnFreedMemory() { return SetThresholds(size_t{128} << 10, size_t{128} << 10); }

}  // namespace seekmap
