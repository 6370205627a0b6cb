// Stereo pairs from the synthetic renderer, and the raw frames a Bumblebee2
// would send for them: each eye through the colour filter, the two
// interleaved byte by byte.
#pragma once

#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/drivers/camera/dc1394/raw_stereo.hpp"
#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"

namespace rapport::drivers::testing {

struct Rendered {
  std::vector<cv::Mat> left, right;  // BGR, the renderer's
  std::vector<cv::Mat> raw16;        // CV_8UC2: Format7 mode 3
};

// `count` consecutive frames of `scenario` ("" = the default) at `size`.
inline Rendered render_bumblebee(const std::string& scenario, cv::Size size, int count, BayerTile tile, int left_byte) {
  auto s = scenario.empty() ? synthetic::default_scenario() : synthetic::load_scenario(scenario);
  Rendered out;
  if (!s) return out;
  s->camera.width = size.width;
  s->camera.height = size.height;
  synthetic::SyntheticSource src(s.value(), {synthetic::Pacing::AsFastAsPossible, {}, 0});
  if (!src.open() || !src.start()) return out;
  hal::StereoFrame f;
  for (int i = 0; i < count; ++i) {
    if (src.grab(f) != hal::GrabStatus::Ok) break;
    cv::Mat l, r, both;
    mosaic(f.left, tile, l);
    mosaic(f.right, tile, r);
    interleave(l, r, left_byte, both);
    out.left.push_back(f.left.clone());
    out.right.push_back(f.right.clone());
    out.raw16.push_back(both);
  }
  return out;
}

// Copies a continuous image into a camera buffer `stride` bytes per row.
inline void copy_rows(const cv::Mat& image, std::uint8_t* dst, std::size_t stride) {
  const std::size_t row = image.cols * image.elemSize();
  for (int y = 0; y < image.rows; ++y) std::memcpy(dst + static_cast<std::size_t>(y) * stride, image.ptr(y), row);
}

}  // namespace rapport::drivers::testing
