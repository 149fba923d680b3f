#ifndef SEEKMAP_DAEMON_APP_NOTIFIER_H_
#define SEEKMAP_DAEMON_APP_NOTIFIER_H_

#include <chrono>
#include <optional>
#include <string>

namespace seekmap::daemon {

// sd_notify(3) messages to systemd (or to any NOTIFY_SOCKET). Without a
// NOTIFY_SOCKET every call is a no-op.
class SystemdNotifier {
 public:
  SystemdNotifier();

  void Ready(const std::string& status) const;
  void Status(const std::string& status) const;
  void Stopping() const;
  void Watchdog() const;
  void ExtendTimeout(std::chrono::microseconds extra) const;

  // Interval at which to send WATCHDOG=1 (half the unit's WatchdogSec), or
  // nullopt when the watchdog is off.
  std::optional<std::chrono::microseconds> watchdog_interval() const { return interval_; }

 private:
  std::optional<std::chrono::microseconds> interval_;
};

}  // namespace seekmap::daemon

#endif  // SEEKMAP_DAEMON_APP_NOTIFIER_H_
