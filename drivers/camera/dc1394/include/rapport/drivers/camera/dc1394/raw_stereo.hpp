// From a camera's raw frame to a hal::StereoFrame's BGR pair: the byte
// deinterleaving of a Bumblebee2's Format7 mode 3, the Bayer tile, the
// demosaicing and the scaling to the output size. Pure computation, no
// libdc1394: the driver and the tests' fake camera (which runs it backwards)
// share it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include <opencv2/core.hpp>

#include "rapport/hal/status.hpp"

namespace rapport::drivers {

// The colour filter on a sensor, named by its 2x2 tile read row by row from
// the top-left pixel (RGGB: R at (0,0), G at (0,1) and (1,0), B at (1,1)).
// Mono is Point Grey's "YYYY": no filter.
enum class BayerTile : std::uint8_t { Mono, RGGB, GRBG, GBRG, BGGR };

const char* to_string(BayerTile t) noexcept;
bool parse_bayer_tile(std::string_view name, BayerTile& out) noexcept;
// Point Grey's BAYER_TILE_MAPPING register (0x1040): four ASCII letters,
// the first in the most significant byte ("RGGB" = 0x52474742).
bool bayer_tile_from_register(std::uint32_t value, BayerTile& out) noexcept;

// OpenCV's demosaicing variants (cv::cvtColor's Bayer codes). Not VNG: it
// allocates on every call, and on the synthetic round trip its error was
// three times bilinear's.
enum class Demosaic : std::uint8_t { Bilinear, EdgeAware };
const char* to_string(Demosaic d) noexcept;
bool parse_demosaic(std::string_view name, Demosaic& out) noexcept;

// One raw 8-bit plane per eye (a Bayer mosaic or grey) to BGR, at the
// sensor's size or half of it (2x2 area averaging). Buffers are made by
// init(); convert() writes into them and into the caller's preallocated
// frames, so it does not allocate.
class RawStereo {
 public:
  // `sensor`: each eye's raw size; `out`: the frames' size, the sensor's or
  // half of it (Bayer sensors need an even size).
  Status init(cv::Size sensor, cv::Size out, BayerTile tile, Demosaic demosaic);
  // What init() refuses, for checking options before there is a camera.
  static Status check_sizes(cv::Size sensor, cv::Size out, BayerTile tile);

  // A Bumblebee2 Format7 mode 3 image: 16 bits per pixel, one byte from each
  // sensor. `left_byte` (0 or 1) is the left sensor's byte in each pixel.
  // `stride` is the bytes per row (at least 2 x sensor width).
  void convert_interleaved(const std::uint8_t* data, std::size_t stride, int left_byte, cv::Mat& left, cv::Mat& right);
  // Two separate 8-bit planes (a pair of cameras), rows `stride` bytes apart.
  void convert_planes(const std::uint8_t* left_data, const std::uint8_t* right_data, std::size_t stride, cv::Mat& left,
                      cv::Mat& right);

  cv::Size sensor() const noexcept { return sensor_; }
  cv::Size out() const noexcept { return out_; }
  BayerTile tile() const noexcept { return tile_; }

 private:
  void to_bgr(const cv::Mat& raw, cv::Mat& bgr_sensor, cv::Mat& out);

  cv::Size sensor_{}, out_{};
  BayerTile tile_ = BayerTile::Mono;
  int code_ = 0;       // cv::cvtColor code from the raw plane to BGR
  cv::Mat planes_[2];  // the deinterleaved eyes, sensor size
  cv::Mat bgr_[2];     // BGR at sensor size, when it is then scaled
};

// cv::resize(src, dst, src.size() / 2, 0, 0, cv::INTER_AREA) for CV_8UC3,
// the same values to the bit, without the buffer OpenCV allocates per call.
// `src` has an even size; `dst` is created at half of it (a no-op once
// allocated).
void halve_area(const cv::Mat& src, cv::Mat& dst);

// The other way, for tests and fake cameras: a BGR image sampled through a
// colour filter (`tile`; Mono takes the grey level) into an 8-bit plane.
void mosaic(const cv::Mat& bgr, BayerTile tile, cv::Mat& raw);
// Two 8-bit planes into one 16-bit-per-pixel interleaved image (CV_8UC2).
void interleave(const cv::Mat& left_raw, const cv::Mat& right_raw, int left_byte, cv::Mat& interleaved);

}  // namespace rapport::drivers
