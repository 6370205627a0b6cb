// The robot link table: one line per link driver (drivers/link/*), after the
// source table in sources.cpp. "none" lives here: it is the absence of a
// link, so there is no driver folder for it.
#include "rapport/daemon/drivers.hpp"
#ifdef RAPPORT_HAVE_LINK_SERIAL
#include "rapport/drivers/link/serial/driver.hpp"
#endif
#ifdef RAPPORT_HAVE_LINK_CAN
#include "rapport/drivers/link/can/driver.hpp"
#endif

namespace rapport::daemon {

namespace {

// No [link.none] keys and no device: the daemon then runs no link thread.
struct NoLink {
  using Device = hal::RobotLink;
  struct Options {};
  static constexpr std::string_view kName = "none";
  static void parse(hal::OptionReader&, Options&) {}
  static Result<std::unique_ptr<hal::RobotLink>> create(const Options&, const hal::DriverContext&) {
    return std::unique_ptr<hal::RobotLink>();
  }
};

constexpr hal::LinkEntry kLinks[] = {
    hal::driver_entry<NoLink>(),
#ifdef RAPPORT_HAVE_LINK_SERIAL
    hal::driver_entry<drivers::link::SerialDriver>(),
#endif
#ifdef RAPPORT_HAVE_LINK_CAN
    hal::driver_entry<drivers::link::CanDriver>(),
#endif
};

constexpr DriverTable<hal::RobotLink> kLinkTable{"link", kLinks};

}  // namespace

const DriverTable<hal::RobotLink>& link_table() noexcept { return kLinkTable; }

LinkConfig::LinkConfig() { kLinkTable.reset(*this, NoLink::kName); }

Result<std::unique_ptr<hal::RobotLink>> make_link(const Config& c) {
  hal::DriverContext context;
  context.fps = c.pipeline.budget.fps;
  return kLinkTable.create(c.link, context);
}

}  // namespace rapport::daemon
