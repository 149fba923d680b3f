#ifndef SEEKMAP_DAEMON_RUNTIME_LOG_H_
#define SEEKMAP_DAEMON_RUNTIME_LOG_H_

#include <string>

namespace seekmap::runtime {

// Minimal logging to stderr with syslog priority prefixes ("<3>"), which
// journald turns into log levels when the daemon runs under systemd.
// Thread-safe: each call is one write(2).
void LogError(const std::string& message);
void LogWarning(const std::string& message);
void LogInfo(const std::string& message);

}  // namespace seekmap::runtime

#endif  // SEEKMAP_DAEMON_RUNTIME_LOG_H_
