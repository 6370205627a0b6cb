// The camera source table: one line per driver. A driver owns its options,
// its [source.NAME] parser and its factory (its folder's driver.hpp); a
// driver left out of the build (no Aravis, no libdc1394) has no RAPPORT_HAVE_ and no line.
#include "rapport/daemon/drivers.hpp"
#include "rapport/daemon/pipeline.hpp"
#include "rapport/drivers/camera/replay/driver.hpp"
#include "rapport/drivers/camera/synthetic/driver.hpp"
#ifdef RAPPORT_HAVE_ARAVIS
#include "rapport/drivers/camera/aravis/driver.hpp"
#endif
#ifdef RAPPORT_HAVE_DC1394
#include "rapport/drivers/camera/dc1394/driver.hpp"
#endif

namespace rapport::daemon {

namespace {

constexpr hal::SourceEntry kSources[] = {
    hal::driver_entry<drivers::synthetic::SyntheticDriver>(),
    hal::driver_entry<drivers::ReplayDriver>(),
#ifdef RAPPORT_HAVE_ARAVIS
    hal::driver_entry<drivers::AravisDriver>(),
#endif
#ifdef RAPPORT_HAVE_DC1394
    hal::driver_entry<drivers::Dc1394Driver>(),
#endif
};

constexpr DriverTable<hal::FrameSource> kSourceTable{"source", kSources};

}  // namespace

const DriverTable<hal::FrameSource>& source_table() noexcept { return kSourceTable; }

SourceConfig::SourceConfig() { kSourceTable.reset(*this, drivers::synthetic::SyntheticDriver::kName); }

Result<std::unique_ptr<hal::FrameSource>> make_source(const Config& c) {
  hal::DriverContext context;
  context.fps = c.pipeline.budget.fps;
  return kSourceTable.create(c.source, context);
}

}  // namespace rapport::daemon
