// The serial link's line in the daemon's link table: its [link.serial]
// options and its factory (see rapport/hal/driver_entry.hpp).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "rapport/drivers/link/serial/serial_link.hpp"
#include "rapport/hal/driver_entry.hpp"

namespace rapport::drivers::link {

struct SerialDriver {
  using Device = hal::RobotLink;
  using Options = SerialOptions;
  static constexpr std::string_view kName = "serial";

  // device, baud (a termios rate), parity ("none" | "even" | "odd").
  static void parse(hal::OptionReader& table, Options& o);
  static Status check(const Options& o);  // a device is required
  static Result<std::unique_ptr<hal::RobotLink>> create(const Options& o, const hal::DriverContext&);
};

}  // namespace rapport::drivers::link
