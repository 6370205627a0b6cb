#include "rapport/daemon/log.hpp"

#include <unistd.h>

#include <cstdio>

namespace rapport::daemon::log {

namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::Info)};
}

// Relaxed: the level is a filter, not a synchronisation point; a thread seeing
// the old level for a moment after SIGHUP is harmless.
void set_level(LogLevel l) noexcept { g_level.store(static_cast<int>(l), std::memory_order_relaxed); }
LogLevel level() noexcept { return static_cast<LogLevel>(g_level.load(std::memory_order_relaxed)); }
bool enabled(LogLevel l) noexcept { return static_cast<int>(l) <= g_level.load(std::memory_order_relaxed); }

void write(LogLevel l, const char* fmt, ...) noexcept {
  char line[1024];
  int n = std::snprintf(line, sizeof line, "<%d>", static_cast<int>(l));
  va_list ap;
  va_start(ap, fmt);
  int m = std::vsnprintf(line + n, sizeof line - static_cast<size_t>(n) - 1, fmt, ap);
  va_end(ap);
  if (m < 0) return;
  size_t len = static_cast<size_t>(n) + static_cast<size_t>(m);
  if (len > sizeof line - 2) len = sizeof line - 2;  // truncated: keep it one line
  line[len++] = '\n';
  ssize_t ignored = ::write(STDERR_FILENO, line, len);
  (void)ignored;
}

}  // namespace rapport::daemon::log
