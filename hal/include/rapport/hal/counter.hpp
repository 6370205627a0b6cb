// A driver's own counter, for STATUS: frames sent, packets resent, errors by
// kind. Camera sources and robot links report theirs the same way, from any
// thread, without allocating or locking (drivers keep them in relaxed
// atomics).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>

namespace rapport::hal {

// `name` is a string literal (it outlives every snapshot that copies it).
struct Counter {
  const char* name = "";
  std::uint64_t value = 0;
};

// Copies as many of `all` as fit into `out`; returns how many.
inline std::size_t put_counters(std::span<Counter> out, std::initializer_list<Counter> all) noexcept {
  const std::size_t n = std::min(out.size(), all.size());
  std::copy_n(all.begin(), n, out.begin());
  return n;
}

}  // namespace rapport::hal
