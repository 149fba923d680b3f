// The vision library's only way to use more than the calling thread: a
// caller-given thread count, never a pool of its own.
#ifndef SEEKMAP_CORE_VISION_PARALLEL_FOR_H_
#define SEEKMAP_CORE_VISION_PARALLEL_FOR_H_

#include <functional>

namespace seekmap::vision {

// Runs fn(i) for i in [0, n) on num_threads threads (the calling one and
// num_threads - 1 it starts and joins). fn must be safe to call
// concurrently for different i.
void ParallelFor(int n, int num_threads, const std::function<void(int)>& fn);

}  // namespace seekmap::vision

#endif  // SEEKMAP_CORE_VISION_PARALLEL_FOR_H_
