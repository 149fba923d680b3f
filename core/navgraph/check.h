// Always-on invariant check of the navgraph library (programmer errors only;
// bad input returns a status). Debian's Abseil has no absl/log, hence this.
#ifndef SEEKMAP_CORE_NAVGRAPH_CHECK_H_
#define SEEKMAP_CORE_NAVGRAPH_CHECK_H_

#include <cstdio>
#include <cstdlib>

#define NAVGRAPH_CHECK(cond, ...)                                                   \
  do {                                                                              \
    if (!(cond)) {                                                                  \
      std::fprintf(stderr, "%s:%d: CHECK failed: %s: ", __FILE__, __LINE__, #cond); \
      std::fprintf(stderr, __VA_ARGS__);                                            \
      std::fputc('\n', stderr);                                                     \
      std::abort();                                                                 \
    }                                                                               \
  } while (false)

#endif  // SEEKMAP_CORE_NAVGRAPH_CHECK_H_
