// The Aravis camera's line in the daemon's source table: its [source.aravis]
// options and its factory (see rapport/hal/driver_entry.hpp).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "rapport/drivers/camera/aravis/aravis_source.hpp"
#include "rapport/hal/driver_entry.hpp"

namespace rapport::drivers {

struct AravisDriver {
  using Device = hal::FrameSource;
  using Options = AravisOptions;
  static constexpr std::string_view kName = "aravis";

  // camera, calibration, stream_priority (the rest of AravisOptions keeps
  // its defaults).
  static void parse(hal::OptionReader& table, Options& o);
  // `--source aravis[:CAMERA]`; no CAMERA takes the first camera found.
  static Status apply_arg(Options& o, const std::string& arg);
  // The camera is asked for [pipeline] fps.
  static std::vector<std::string> files(const Options& o) {
    return o.calibration_path.empty() ? std::vector<std::string>{} : std::vector<std::string>{o.calibration_path};
  }
  static Status validate(const Options& o);  // the calibration read, for the frames' size
  static Result<std::unique_ptr<hal::FrameSource>> create(const Options& o, const hal::DriverContext& context);
};

}  // namespace rapport::drivers
