// The clocks: CLOCK_MONOTONIC for intervals, deadlines and capture order,
// CLOCK_REALTIME for wall time on the wire. Both are served from the vDSO:
// no system call, safe on the per-frame path.
#pragma once

#include <time.h>

#include <cstdint>

namespace rapport::hal {

inline std::int64_t clock_ns(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
inline std::int64_t mono_ns() noexcept { return clock_ns(CLOCK_MONOTONIC); }
inline std::int64_t wall_ns() noexcept { return clock_ns(CLOCK_REALTIME); }

}  // namespace rapport::hal
