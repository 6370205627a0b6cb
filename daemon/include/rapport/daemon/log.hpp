// Logging to stderr with sd-daemon priority prefixes ("<3>..."), so journald
// files each line at its level. One write() per line keeps lines whole when
// threads log at once. Not for the per-frame path: it formats and does I/O.
#pragma once

#include <atomic>
#include <cstdarg>

#include "rapport/daemon/config.hpp"

namespace rapport::daemon::log {

void set_level(LogLevel level) noexcept;
LogLevel level() noexcept;
bool enabled(LogLevel level) noexcept;

void write(LogLevel level, const char* fmt, ...) noexcept __attribute__((format(printf, 2, 3)));

#define RAPPORT_LOG(level, ...)                                                                    \
  do {                                                                                             \
    if (::rapport::daemon::log::enabled(level)) ::rapport::daemon::log::write(level, __VA_ARGS__); \
  } while (0)
#define LOG_ERROR(...) RAPPORT_LOG(::rapport::daemon::LogLevel::Error, __VA_ARGS__)
#define LOG_WARN(...) RAPPORT_LOG(::rapport::daemon::LogLevel::Warning, __VA_ARGS__)
#define LOG_NOTICE(...) RAPPORT_LOG(::rapport::daemon::LogLevel::Notice, __VA_ARGS__)
#define LOG_INFO(...) RAPPORT_LOG(::rapport::daemon::LogLevel::Info, __VA_ARGS__)
#define LOG_DEBUG(...) RAPPORT_LOG(::rapport::daemon::LogLevel::Debug, __VA_ARGS__)

}  // namespace rapport::daemon::log
