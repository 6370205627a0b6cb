// The link to the robot controller (PeopleBot serial, SocketCAN).
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "rapport/hal/status.hpp"

namespace rapport::hal {

// What the controller receives for each tracked person, once per frame.
struct PersonScore {
  std::uint8_t id = 0;
  float interest = 0.f;        // [0, 1]
  float human_response = 0.f;  // HR, [0, 1]
  float distance_m = 0.f;
  float angle_deg = 0.f;       // to the robot heading, + to the right
};

class RobotLink {
 public:
  virtual ~RobotLink() = default;
  virtual std::string_view kind() const noexcept = 0;
  virtual Status open() = 0;
  // Called once per frame from the link thread; must not block for long.
  virtual Status publish(std::span<const PersonScore> people, std::uint64_t sequence) noexcept = 0;
  virtual void close() noexcept = 0;
};

}  // namespace rapport::hal
