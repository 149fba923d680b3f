#include "core/vision/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace seekmap::vision {

void ParallelFor(int n, int num_threads, const std::function<void(int)>& fn) {
  const int threads = std::max(1, std::min(num_threads, n));
  if (threads == 1) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int i = next++; i < n; i = next++) fn(i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

}  // namespace seekmap::vision
