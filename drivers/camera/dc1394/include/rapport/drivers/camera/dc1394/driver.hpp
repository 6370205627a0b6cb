// The dc1394 camera's line in the daemon's source table: its [source.dc1394]
// options and its factory (see rapport/hal/driver_entry.hpp).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "rapport/drivers/camera/dc1394/dc1394_source.hpp"
#include "rapport/hal/driver_entry.hpp"

namespace rapport::drivers {

struct Dc1394Driver {
  using Device = hal::FrameSource;
  using Options = Dc1394Options;
  static constexpr std::string_view kName = "dc1394";

  // layout, guid, guid_left, guid_right, mode, fps, iso_speed, left_byte, bayer,
  // demosaic, sensor_width, sensor_height, width, height, calibration,
  // dma_buffers, capture_priority.
  static void parse(hal::OptionReader& table, Options& o);
  // `--source dc1394[:GUID]`.
  static Status apply_arg(Options& o, const std::string& arg);
  static Status check(const Options& o);  // a pair names both cameras; GUIDs are hex
  static std::vector<std::string> files(const Options& o) {
    return o.calibration_path.empty() ? std::vector<std::string>{} : std::vector<std::string>{o.calibration_path};
  }
  static Status validate(const Options& o);  // the calibration read, for the frames' size
  // The camera is asked for `fps`, or [pipeline] fps when it is 0.
  static Result<std::unique_ptr<hal::FrameSource>> create(const Options& o, const hal::DriverContext& context);
};

}  // namespace rapport::drivers
