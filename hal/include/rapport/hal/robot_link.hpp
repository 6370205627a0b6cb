// The link to the robot controller (PeopleBot serial, SocketCAN).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>

#include "rapport/hal/person.hpp"
#include "rapport/hal/status.hpp"

namespace rapport::hal {

// What the controller receives once per processed frame.
struct LinkFrame {
  std::uint64_t sequence = 0;
  std::int64_t capture_wall_ns = 0;
  People people;
};

// One of a driver's own counters, for STATUS: frames sent, errors by kind.
// `name` is a string literal (it outlives every snapshot that copies it).
struct LinkCounter {
  const char* name = "";
  std::uint64_t value = 0;
};
inline constexpr std::size_t kMaxLinkCounters = 24;

// Copies as many of `all` as fit into `out`; returns how many.
inline std::size_t put_counters(std::span<LinkCounter> out, std::initializer_list<LinkCounter> all) noexcept {
  const std::size_t n = std::min(out.size(), all.size());
  std::copy_n(all.begin(), n, out.begin());
  return n;
}

// Life cycle: open() -> publish()* -> close(), all on the daemon's link
// thread, never the pipeline's: a slow or blocked link costs frames of the
// link, not of perception. open() may allocate and do I/O; publish() must
// not allocate. Errors are values, never exceptions.
class RobotLink {
 public:
  virtual ~RobotLink() = default;
  virtual std::string_view kind() const noexcept = 0;
  virtual Status open() = 0;
  virtual Status publish(const LinkFrame& frame) noexcept = 0;
  virtual void close() noexcept = 0;

  // A link with work of its own between frames (a heartbeat, answering the
  // controller) asks to be serviced at least this often, also while the
  // pipeline sends nothing; zero: publish() is enough. service() is bound
  // by the same rules as publish(); a failure closes and reopens the link.
  virtual std::chrono::milliseconds service_period() const noexcept { return std::chrono::milliseconds(0); }
  virtual Status service() noexcept { return Status::ok(); }

  // Any thread, any time (STATUS asks from the pipeline thread): the
  // driver's own counters into `out`, returning how many it wrote. Must not
  // allocate or lock: drivers keep them in relaxed atomics.
  virtual std::size_t report_counters(std::span<LinkCounter> out) const noexcept {
    (void)out;
    return 0;
  }
};

}  // namespace rapport::hal
