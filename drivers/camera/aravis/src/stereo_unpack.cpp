#include "rapport/drivers/camera/aravis/stereo_unpack.hpp"

#include <opencv2/imgproc.hpp>

namespace rapport::drivers {

bool parse_pixel_code(std::string_view name, PixelCode& out) noexcept {
  struct Entry {
    std::string_view name;
    PixelCode code;
  };
  static constexpr Entry kTable[] = {
      {"Mono8", PixelCode::Mono8},       {"RGB8", PixelCode::RGB8},         {"RGB8Packed", PixelCode::RGB8},
      {"BGR8", PixelCode::BGR8},         {"BGR8Packed", PixelCode::BGR8},   {"BayerRG8", PixelCode::BayerRG8},
      {"BayerGR8", PixelCode::BayerGR8}, {"BayerGB8", PixelCode::BayerGB8}, {"BayerBG8", PixelCode::BayerBG8},
  };
  for (const Entry& e : kTable) {
    if (e.name == name) {
      out = e.code;
      return true;
    }
  }
  return false;
}

int bytes_per_pixel(PixelCode code) noexcept { return code == PixelCode::RGB8 || code == PixelCode::BGR8 ? 3 : 1; }

bool is_bayer(PixelCode code) noexcept {
  return code == PixelCode::BayerRG8 || code == PixelCode::BayerGR8 || code == PixelCode::BayerGB8 ||
         code == PixelCode::BayerBG8;
}

cv::Size stereo_region(cv::Size eye, AravisOptions::Layout layout) noexcept {
  return layout == AravisOptions::Layout::SideBySide ? cv::Size(2 * eye.width, eye.height)
                                                     : cv::Size(eye.width, 2 * eye.height);
}

namespace {

// GenICam names the Bayer tile by its first row (RG = R at (0,0), G at
// (0,1)); OpenCV's RGGB-style aliases use the same convention.
int conversion(PixelCode code) noexcept {
  switch (code) {
    case PixelCode::Mono8: return cv::COLOR_GRAY2BGR;
    case PixelCode::RGB8: return cv::COLOR_RGB2BGR;
    case PixelCode::BGR8: return -1;
    case PixelCode::BayerRG8: return cv::COLOR_BayerRGGB2BGR;
    case PixelCode::BayerGR8: return cv::COLOR_BayerGRBG2BGR;
    case PixelCode::BayerGB8: return cv::COLOR_BayerGBRG2BGR;
    case PixelCode::BayerBG8: return cv::COLOR_BayerBGGR2BGR;
  }
  return -1;
}

void convert(const cv::Mat& src, PixelCode code, cv::Mat& dst) {
  const int c = conversion(code);
  if (c < 0) src.copyTo(dst);
  else cv::cvtColor(src, dst, c);
}

}  // namespace

void unpack_stereo(const unsigned char* data, cv::Size eye, AravisOptions::Layout layout, PixelCode code, cv::Mat& left,
                   cv::Mat& right) {
  const int type = bytes_per_pixel(code) == 3 ? CV_8UC3 : CV_8UC1;
  const cv::Size region = stereo_region(eye, layout);
  const std::size_t stride = static_cast<std::size_t>(region.width) * static_cast<std::size_t>(bytes_per_pixel(code));
  auto* base = const_cast<unsigned char*>(data);  // the Mat headers are only read
  left.create(eye, CV_8UC3);
  right.create(eye, CV_8UC3);
  if (layout == AravisOptions::Layout::SideBySide) {
    const cv::Mat l(eye, type, base, stride);
    const cv::Mat r(eye, type, base + stride / 2, stride);
    convert(l, code, left);
    convert(r, code, right);
  } else {
    // Every other row: a step of two rows.
    const cv::Mat l(eye, type, base, 2 * stride);
    const cv::Mat r(eye, type, base + stride, 2 * stride);
    convert(l, code, left);
    convert(r, code, right);
  }
}

}  // namespace rapport::drivers
