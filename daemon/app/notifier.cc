#include "daemon/app/notifier.h"

#include <systemd/sd-daemon.h>

namespace seekmap::daemon {

SystemdNotifier::SystemdNotifier() {
  uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    interval_ = std::chrono::microseconds(usec / 2);
  }
}

void SystemdNotifier::Ready(const std::string& status) const {
  sd_notify(0, ("READY=1\nSTATUS=" + status).c_str());
}
void SystemdNotifier::Status(const std::string& status) const {
  sd_notify(0, ("STATUS=" + status).c_str());
}
void SystemdNotifier::Stopping() const { sd_notify(0, "STOPPING=1\nSTATUS=stopping"); }
void SystemdNotifier::Watchdog() const { sd_notify(0, "WATCHDOG=1"); }
void SystemdNotifier::ExtendTimeout(std::chrono::microseconds extra) const {
  sd_notify(0, ("EXTEND_TIMEOUT_USEC=" + std::to_string(extra.count())).c_str());
}

}  // namespace seekmap::daemon
