// The options of the dc1394 driver: modes by name, GUIDs, and what can be
// checked of them before there is a bus.
#include <array>
#include <cmath>
#include <cstdio>
#include <string_view>

#include "modes.hpp"
#include "rapport/drivers/camera/dc1394/dc1394_source.hpp"

namespace rapport::drivers {

namespace dc1394_modes {

namespace {

constexpr std::array<ModeName, 13> kModes{{
    {"format7_0", DC1394_VIDEO_MODE_FORMAT7_0, 0, 0},
    {"format7_1", DC1394_VIDEO_MODE_FORMAT7_1, 0, 0},
    {"format7_2", DC1394_VIDEO_MODE_FORMAT7_2, 0, 0},
    {"format7_3", DC1394_VIDEO_MODE_FORMAT7_3, 0, 0},
    {"format7_4", DC1394_VIDEO_MODE_FORMAT7_4, 0, 0},
    {"format7_5", DC1394_VIDEO_MODE_FORMAT7_5, 0, 0},
    {"format7_6", DC1394_VIDEO_MODE_FORMAT7_6, 0, 0},
    {"format7_7", DC1394_VIDEO_MODE_FORMAT7_7, 0, 0},
    {"640x480_mono8", DC1394_VIDEO_MODE_640x480_MONO8, 640, 480},
    {"800x600_mono8", DC1394_VIDEO_MODE_800x600_MONO8, 800, 600},
    {"1024x768_mono8", DC1394_VIDEO_MODE_1024x768_MONO8, 1024, 768},
    {"1280x960_mono8", DC1394_VIDEO_MODE_1280x960_MONO8, 1280, 960},
    {"1600x1200_mono8", DC1394_VIDEO_MODE_1600x1200_MONO8, 1600, 1200},
}};

}  // namespace

const ModeName* find_mode(std::string_view name) noexcept {
  for (const ModeName& m : kModes)
    if (m.name == name) return &m;
  return nullptr;
}

bool is_format7(dc1394video_mode_t m) noexcept {
  return m >= DC1394_VIDEO_MODE_FORMAT7_MIN && m <= DC1394_VIDEO_MODE_FORMAT7_MAX;
}

bool iso_speed(int mbps, dc1394speed_t& out) noexcept {
  int s = 100;
  for (int i = DC1394_ISO_SPEED_MIN; i <= DC1394_ISO_SPEED_MAX; ++i, s *= 2) {
    if (s == mbps) {
      out = static_cast<dc1394speed_t>(i);
      return true;
    }
  }
  return false;
}

bool fixed_rate(double fps, dc1394framerate_t& out) noexcept {
  double r = 1.875;
  for (int i = DC1394_FRAMERATE_MIN; i <= DC1394_FRAMERATE_MAX; ++i, r *= 2) {
    if (std::abs(r - fps) < 1e-3) {
      out = static_cast<dc1394framerate_t>(i);
      return true;
    }
  }
  return false;
}

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace dc1394_modes

using dc1394_modes::find_mode;
using dc1394_modes::is_format7;
using dc1394_modes::iso_speed;
using dc1394_modes::ModeName;
using dc1394_modes::size_text;

bool parse_guid(const std::string& text, std::uint64_t& out) noexcept {
  std::string_view t = text;
  if (t.size() > 2 && t[0] == '0' && (t[1] == 'x' || t[1] == 'X')) t.remove_prefix(2);
  if (t.empty() || t.size() > 16) return false;
  std::uint64_t v = 0;
  for (char ch : t) {
    int d = -1;
    if (ch >= '0' && ch <= '9') d = ch - '0';
    else if (ch >= 'a' && ch <= 'f') d = ch - 'a' + 10;
    else if (ch >= 'A' && ch <= 'F') d = ch - 'A' + 10;
    if (d < 0) return false;
    v = v * 16 + static_cast<std::uint64_t>(d);
  }
  out = v;
  return true;
}

std::string guid_text(std::uint64_t guid) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(guid));
  return text;
}

Status check_options(const Dc1394Options& o) {
  const bool bumblebee = o.layout == Dc1394Options::Layout::Bumblebee2;
  const ModeName* mode = find_mode(o.mode);
  if (mode == nullptr) return Status::error("unknown mode '" + o.mode + "' (format7_0..format7_7 or WxH_mono8)");
  if (bumblebee && !is_format7(mode->mode))
    return Status::error("a Bumblebee2 sends both eyes in a Format7 mode, not " + o.mode);
  if (!is_format7(mode->mode) && cv::Size(mode->width, mode->height) != o.sensor_size)
    return Status::error("mode " + o.mode + " is " + size_text(cv::Size(mode->width, mode->height)) +
                         ", the sensor size " + size_text(o.sensor_size));
  dc1394speed_t speed{};
  if (!iso_speed(o.iso_speed, speed))
    return Status::error("iso_speed " + std::to_string(o.iso_speed) + " is not 100, 200, 400, 800, 1600 or 3200");
  if (o.left_byte != 0 && o.left_byte != 1) return Status::error("left_byte must be 0 or 1");
  BayerTile tile{};
  if (!o.bayer.empty() && !parse_bayer_tile(o.bayer, tile))
    return Status::error("bayer '" + o.bayer + "' is not RGGB, GRBG, GBRG, BGGR or YYYY");
  if (o.dma_buffers < 2) return Status::error("dma_buffers must be at least 2");
  if (o.capture_priority < 0 || o.capture_priority > 99) return Status::error("capture_priority must be 0 to 99");
  if (o.fps <= 0) return Status::error("the frame rate must be positive");
  // The tile may only be known from the camera: Mono checks what holds for every tile.
  if (Status s = RawStereo::check_sizes(o.sensor_size, o.frame_size, tile); !s) return s;
  std::uint64_t g = 0;
  if (bumblebee) {
    if (!o.guid.empty() && !parse_guid(o.guid, g)) return Status::error("guid '" + o.guid + "' is not hexadecimal");
    return Status::ok();
  }
  if (o.guid_left.empty() || o.guid_right.empty()) return Status::error("a pair needs guid_left and guid_right");
  std::uint64_t g2 = 0;
  if (!parse_guid(o.guid_left, g)) return Status::error("guid_left '" + o.guid_left + "' is not hexadecimal");
  if (!parse_guid(o.guid_right, g2)) return Status::error("guid_right '" + o.guid_right + "' is not hexadecimal");
  if (g == g2) return Status::error("guid_left and guid_right are the same camera");
  return Status::ok();
}

}  // namespace rapport::drivers
