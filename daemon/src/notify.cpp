#include "rapport/daemon/notify.hpp"

#include <systemd/sd-daemon.h>

#include "rapport/hal/clock.hpp"

namespace rapport::daemon::notify {

namespace {
// unset_environment = 0: the variables stay for later calls from any thread.
void send(const std::string& text) { sd_notify(0, text.c_str()); }
}  // namespace

void ready(const std::string& s) { send("READY=1\nSTATUS=" + s); }
void status(const std::string& s) { send("STATUS=" + s); }

void reloading() {
  // RELOADING=1 wants MONOTONIC_USEC since systemd 253; older managers ignore it.
  const auto usec = static_cast<unsigned long long>(hal::mono_ns() / 1000);
  send("RELOADING=1\nMONOTONIC_USEC=" + std::to_string(usec));
}

void stopping() { send("STOPPING=1"); }
void watchdog() { send("WATCHDOG=1"); }

std::optional<std::uint64_t> watchdog_usec() {
  uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) return usec;
  return std::nullopt;
}

}  // namespace rapport::daemon::notify
