#include "daemon/runtime/log.h"

#include <unistd.h>

#include <cstdlib>

namespace seekmap::runtime {
namespace {

// Under systemd (JOURNAL_STREAM set) use <N> priority prefixes; on a
// terminal use words.
void Write(int priority, const char* word, const std::string& message) {
  static const bool journal = std::getenv("JOURNAL_STREAM") != nullptr;
  // Built with append: GCC 12's -Wrestrict misfires on "<" + to_string(..).
  std::string line;
  line.reserve(message.size() + 32);
  if (journal) {
    line.append("<").append(std::to_string(priority)).append(">seekmapd: ");
  } else {
    line.append("seekmapd: ").append(word);
  }
  line += message;
  line += '\n';
  const char* p = line.data();
  size_t left = line.size();
  while (left > 0) {
    const ssize_t n = ::write(STDERR_FILENO, p, left);
    if (n <= 0) return;
    p += n;
    left -= static_cast<size_t>(n);
  }
}

}  // namespace

void LogError(const std::string& message) { Write(3, "error: ", message); }
void LogWarning(const std::string& message) { Write(4, "warning: ", message); }
void LogInfo(const std::string& message) { Write(6, "", message); }

}  // namespace seekmap::runtime
