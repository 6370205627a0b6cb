#include "rapport/drivers/link/serial/driver.hpp"

namespace rapport::drivers::link {

void SerialDriver::parse(hal::OptionReader& t, Options& o) {
  t.get("device", o.device);
  std::int64_t baud = 0;
  if (t.get("baud", baud)) {
    if (baud > 0 && baud <= 4'000'000 && serial_baud_supported(static_cast<int>(baud))) o.baud = static_cast<int>(baud);
    else t.fail("baud", "must be one of 1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400");
  }
  const int parity = t.get_choice("parity", {"none", "even", "odd"});
  if (parity >= 0) o.parity = static_cast<SerialOptions::Parity>(parity);
}

Status SerialDriver::check(const Options& o) {
  if (o.device.empty()) return Status::error("device: required when kind = \"serial\"");
  return Status::ok();
}

Result<std::unique_ptr<hal::RobotLink>> SerialDriver::create(const Options& o, const hal::DriverContext&) {
  return std::unique_ptr<hal::RobotLink>(std::make_unique<SerialLink>(o));
}

}  // namespace rapport::drivers::link
