// Process-wide heap policy for the real-time loops (call once, early in
// main(); not from the libraries). glibc hands freed blocks of 128 KiB and
// more (any 320x240 float image) straight back to the kernel, and the next
// allocation of that size page-faults on each of its 4 KiB pages and has
// them zero-filled: in the RFCH detector that cost more than the
// arithmetic (rfch_benchmark BM_TenObjects640, docs/vision-eval.md).
// KeepFreedMemory makes blocks below mmap_threshold come from the heap and
// lets up to trim_threshold of free memory stay at its top for reuse.
#ifndef SEEKMAP_CORE_COMMON_HEAP_POLICY_H_
#define SEEKMAP_CORE_COMMON_HEAP_POLICY_H_

#include <cstddef>

namespace seekmap {

inline constexpr size_t kDefaultMmapThresholdBytes = size_t{16} << 20;
inline constexpr size_t kDefaultTrimThresholdBytes = size_t{64} << 20;

// False when the C library refuses (or is not glibc).
bool KeepFreedMemory(size_t mmap_threshold_bytes = kDefaultMmapThresholdBytes,
                     size_t trim_threshold_bytes = kDefaultTrimThresholdBytes);

// glibc's defaults (128 KiB both; fixed, not the adaptive threshold glibc
// starts with): for benchmarks that compare the two policies.
bool ReturnFreedMemory();

}  // namespace seekmap

#endif  // SEEKMAP_CORE_COMMON_HEAP_POLICY_H_
