#include "core/common/check.h"

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace seekmap::internal {

void CheckFailed(const char* file, int line, const char* condition, const char* format, ...) {
  std::fprintf(stderr, "%s:%d: CHECK failed: %s", file, line, condition);
  if (format != nullptr && format[0] == ' ' && format[1] != '\0') {
    std::fputs(": ", stderr);
    va_list args;
    va_start(args, format);
    std::vfprintf(stderr, format + 1, args);
    va_end(args);
  }
  std::fputc('\n', stderr);
  std::fflush(stderr);
  std::abort();
}

void CheckOkFailed(const char* file, int line, const char* expression, const absl::Status& status) {
  std::fprintf(stderr, "%s:%d: CHECK_OK failed: %s: %s\n", file, line, expression,
               std::string(status.ToString()).c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace seekmap::internal
