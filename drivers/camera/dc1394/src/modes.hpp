// IIDC video modes, speeds and rates by name, for the dc1394 driver's
// options (private to rapport_dc1394).
#pragma once

#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "rapport/drivers/camera/dc1394/dc1394_calls.hpp"

namespace rapport::drivers::dc1394_modes {

struct ModeName {
  std::string_view name;
  dc1394video_mode_t mode;
  int width, height;  // fixed modes; Format7 takes the configured sensor size
};

// The mode [source.dc1394] mode names; null for none.
const ModeName* find_mode(std::string_view name) noexcept;
bool is_format7(dc1394video_mode_t m) noexcept;
// Mb/s (100 .. 3200) to libdc1394's speed.
bool iso_speed(int mbps, dc1394speed_t& out) noexcept;
// One of the fixed IIDC rates, 1.875 fps doubling to 240.
bool fixed_rate(double fps, dc1394framerate_t& out) noexcept;
std::string size_text(cv::Size s);

}  // namespace rapport::drivers::dc1394_modes
