// systemd's notify protocol (sd_notify over $NOTIFY_SOCKET). Every call is a
// no-op when the daemon does not run under systemd (no NOTIFY_SOCKET).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace rapport::daemon::notify {

void ready(const std::string& status);
void status(const std::string& status);
void reloading();
void stopping();
void watchdog();

// The watchdog period systemd asked for (WATCHDOG_USEC, honouring
// WATCHDOG_PID), or nothing when the watchdog is off.
std::optional<std::uint64_t> watchdog_usec();

}  // namespace rapport::daemon::notify
