// Invariant checks for every layer (Drake's three kinds of checks, here two):
//
//   SEEKMAP_CHECK(cond) / SEEKMAP_CHECK(cond, "format %d", args...)
//       Always on. A false condition is a programmer error: it prints
//       "FILE:LINE: CHECK failed: cond: message" to stderr and aborts.
//   SEEKMAP_DCHECK(cond, ...)
//       The same in debug builds only (NDEBUG: the condition is not evaluated).
//   SEEKMAP_CHECK_OK(status_expr)
//       Always on: an absl::Status that must be OK (its message is printed).
//
// Bad input (a file, a request, a device telegram) is never checked with
// these: it returns a status (core/common/status_macros.h). Debian 12's
// Abseil has no absl/log, hence these macros. The message is formatted only
// when the check fails.
#ifndef SEEKMAP_CORE_COMMON_CHECK_H_
#define SEEKMAP_CORE_COMMON_CHECK_H_

#include "absl/status/status.h"

namespace seekmap::internal {

// Prints the failure and aborts. `format` is printf-style and starts with a
// space that is not printed (" " alone: no message).
[[noreturn]] void CheckFailed(const char* file, int line, const char* condition, const char* format,
                              ...) __attribute__((format(printf, 4, 5)));
[[noreturn]] void CheckOkFailed(const char* file, int line, const char* expression,
                                const absl::Status& status);

}  // namespace seekmap::internal

// The " " before the arguments makes the message optional (a message must
// be a string literal); CheckFailed drops that leading space.
#define SEEKMAP_CHECK(condition, ...)                                                    \
  do {                                                                                   \
    if (!(condition)) [[unlikely]] {                                                     \
      ::seekmap::internal::CheckFailed(__FILE__, __LINE__, #condition, " " __VA_ARGS__); \
    }                                                                                    \
  } while (false)

#define SEEKMAP_CHECK_OK(expression)                                                              \
  do {                                                                                            \
    const ::absl::Status seekmap_check_status_ = (expression);                                    \
    if (!seekmap_check_status_.ok()) [[unlikely]] {                                               \
      ::seekmap::internal::CheckOkFailed(__FILE__, __LINE__, #expression, seekmap_check_status_); \
    }                                                                                             \
  } while (false)

#ifdef NDEBUG
#define SEEKMAP_DCHECK(condition, ...) \
  do {                                 \
  } while (false && (condition))
#else
#define SEEKMAP_DCHECK(condition, ...) SEEKMAP_CHECK(condition, __VA_ARGS__)
#endif

#endif  // SEEKMAP_CORE_COMMON_CHECK_H_
