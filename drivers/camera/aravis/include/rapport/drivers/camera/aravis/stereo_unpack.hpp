// Splitting one camera image that holds both eyes into a hal::StereoFrame
// pair, converting the pixel format to BGR. Pure computation, no Aravis.
#pragma once

#include <cstdint>
#include <string_view>

#include <opencv2/core.hpp>

#include "rapport/drivers/camera/aravis/aravis_source.hpp"

namespace rapport::drivers {

enum class PixelCode : std::uint8_t { Mono8, RGB8, BGR8, BayerRG8, BayerGR8, BayerGB8, BayerBG8 };

// GenICam PixelFormat name -> code; false when unsupported.
bool parse_pixel_code(std::string_view name, PixelCode& out) noexcept;
int bytes_per_pixel(PixelCode code) noexcept;
bool is_bayer(PixelCode code) noexcept;

// Size of the camera image holding two `eye`-sized views in `layout`.
cv::Size stereo_region(cv::Size eye, AravisOptions::Layout layout) noexcept;

// `data` is a stereo_region()-sized image, rows packed (stride = width * bpp).
// `left`/`right` are created as eye-sized CV_8UC3 (a no-op once allocated).
// Only wraps `data` in Mat headers, so no copy beyond the conversion itself.
void unpack_stereo(const unsigned char* data, cv::Size eye, AravisOptions::Layout layout, PixelCode code, cv::Mat& left,
                   cv::Mat& right);

}  // namespace rapport::drivers
