// The SocketCAN link's line in the daemon's link table: its [link.can]
// options and its factory (see rapport/hal/driver_entry.hpp).
#pragma once

#include <memory>
#include <string_view>

#include "rapport/drivers/link/can/can_link.hpp"
#include "rapport/hal/driver_entry.hpp"

namespace rapport::drivers::link {

struct CanDriver {
  using Device = hal::RobotLink;
  using Options = CanOptions;
  static constexpr std::string_view kName = "can";

  // interface (a network interface name), base_id (a multiple of 0x20 up to
  // 0x7E0, so base_id + 0x1F is still an 11-bit id), bitrate (CiA's rates).
  static void parse(hal::OptionReader& table, Options& o);
  static Status check(const Options& o);  // an interface name the kernel can take
  static Result<std::unique_ptr<hal::RobotLink>> create(const Options& o, const hal::DriverContext&);
};

}  // namespace rapport::drivers::link
