#ifndef SEEKMAP_TOOLS_EVAL_PEAK_RSS_H_
#define SEEKMAP_TOOLS_EVAL_PEAK_RSS_H_

#include <sys/resource.h>

namespace seekmap::eval {

// Peak resident set size of this process so far, MiB (getrusage).
inline double PeakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

}  // namespace seekmap::eval

#endif  // SEEKMAP_TOOLS_EVAL_PEAK_RSS_H_
