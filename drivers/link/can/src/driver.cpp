#include "rapport/drivers/link/can/driver.hpp"

#include <net/if.h>

namespace rapport::drivers::link {

void CanDriver::parse(hal::OptionReader& t, Options& o) {
  t.get("interface", o.interface);
  std::int64_t base = 0;
  if (t.get("base_id", base)) {
    if (base >= 0 && base <= kCanMaxBaseId && base % kCanIdSpan == 0) o.base_id = static_cast<std::uint32_t>(base);
    else
      t.fail("base_id",
             "must be a multiple of 0x20 (32) from 0 to 0x7E0 (2016): the link uses base_id .. base_id + 0x1F, "
             "11-bit ids");
  }
  std::int64_t bitrate = 0;
  if (t.get("bitrate", bitrate)) {
    if (bitrate > 0 && bitrate <= 1'000'000 && can_bitrate_supported(static_cast<int>(bitrate)))
      o.bitrate = static_cast<int>(bitrate);
    else t.fail("bitrate", "must be one of 10000, 20000, 50000, 100000, 125000, 250000, 500000, 800000, 1000000");
  }
}

Status CanDriver::check(const Options& o) {
  if (o.interface.empty()) return Status::error("interface: required when kind = \"can\"");
  // The kernel's limit (IFNAMSIZ, with its terminating NUL) and its rules.
  if (o.interface.size() >= IFNAMSIZ || o.interface.find_first_of("/ \t:") != std::string::npos || o.interface == "." ||
      o.interface == "..")
    return Status::error("interface: \"" + o.interface + "\" is not a network interface name (at most " +
                         std::to_string(IFNAMSIZ - 1) + " characters, no '/', ':' or blanks)");
  return Status::ok();
}

Result<std::unique_ptr<hal::RobotLink>> CanDriver::create(const Options& o, const hal::DriverContext&) {
  return std::unique_ptr<hal::RobotLink>(std::make_unique<CanLink>(o));
}

}  // namespace rapport::drivers::link
