#include "png_decode.hpp"

#include <png.h>

namespace rapport::drivers {
namespace {

std::string size_text(png_uint_32 w, png_uint_32 h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

Status decode_png(const unsigned char* data, std::size_t size, const std::string& file, cv::Size expected, int type,
                  cv::Mat& out) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, data, size))
    return Status::error("cannot decode '" + file + "' as PNG: " + image.message);
  const auto fail = [&](const std::string& why) {
    png_image_free(&image);
    return Status::error("'" + file + "' " + why);
  };
  if (image.width != static_cast<png_uint_32>(expected.width) ||
      image.height != static_cast<png_uint_32>(expected.height))
    return fail("is " + size_text(image.width, image.height) + ", the calibration says " +
                size_text(static_cast<png_uint_32>(expected.width), static_cast<png_uint_32>(expected.height)));
  // The file's own format: 16-bit files are "linear" to libpng. Converting
  // between 8 and 16 bits would change the values (a gamma curve), so the
  // depth must be the one stored.
  const bool sixteen = (image.format & PNG_FORMAT_FLAG_LINEAR) != 0;
  const bool colour = (image.format & PNG_FORMAT_FLAG_COLOR) != 0;
  if (type == CV_16UC1) {
    if (!sixteen || colour) return fail("is not a 16-bit grey PNG (a depth image is)");
    image.format = PNG_FORMAT_LINEAR_Y;
  } else {
    if (sixteen) return fail("is a 16-bit PNG; an 8-bit image was expected");
    image.format = PNG_FORMAT_BGR;
  }
  out.create(expected, type);
  // The stride counts components (8- or 16-bit), not bytes.
  const auto stride = static_cast<png_int_32>(out.step[0] / out.elemSize1());
  if (!png_image_finish_read(&image, nullptr, out.data, stride, nullptr))  // frees `image` either way
    return Status::error("cannot decode '" + file + "' as PNG: " + image.message);
  return Status::ok();
}

}  // namespace rapport::drivers
