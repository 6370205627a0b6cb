// The link to the robot controller (PeopleBot serial, SocketCAN).
#pragma once

#include <chrono>
#include <cstdint>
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
};

}  // namespace rapport::hal
