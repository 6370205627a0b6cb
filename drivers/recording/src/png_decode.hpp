// A recorded PNG into a preallocated image, through libpng's simplified API:
// the header is read and checked against the size the recording declares
// before any pixel is decoded (a 12000x12000 image is refused, not
// decoded), and libpng's messages come back as the error instead of being
// printed on stderr. Internal to the recording reader.
#pragma once

#include <cstddef>
#include <string>

#include <opencv2/core.hpp>

#include "rapport/hal/status.hpp"

namespace rapport::drivers {

// `type` is CV_8UC3 (8-bit colour or grey, delivered as BGR) or CV_16UC1
// (16-bit grey, values as stored). `out` is (re)allocated only when its size
// or type differ. On failure `out` may hold part of the image: callers must
// not use it. Messages name `file`.
Status decode_png(const unsigned char* data, std::size_t size, const std::string& file, cv::Size expected, int type,
                  cv::Mat& out);

}  // namespace rapport::drivers
