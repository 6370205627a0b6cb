// A colour texture with its mip pyramid, sampled trilinearly at the level
// matching a pixel's footprint (private to rapport_synthetic).
//
// Why: a face texture seen from 3 m covers ~4 texels per pixel; point or
// bilinear sampling then picks a few texels per pixel and aliases the eye
// and mouth contrasts a face detector keys on. Averaging the footprint, as a
// camera's pixels do, keeps them.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include <opencv2/core.hpp>

namespace rapport::drivers::synthetic {

// Bilinear sample of a CV_8UC3 image (at least 2x2) at (x, y), texel
// centres at integers, clamped to the border.
inline cv::Vec3f bilinear3(const cv::Mat& img, float x, float y) noexcept {
  x = std::clamp(x, 0.f, static_cast<float>(img.cols - 1) - 1e-3f);
  y = std::clamp(y, 0.f, static_cast<float>(img.rows - 1) - 1e-3f);
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const float fx = x - static_cast<float>(ix), fy = y - static_cast<float>(iy);
  const std::uint8_t* r0 = img.ptr<std::uint8_t>(iy) + 3 * ix;
  const std::uint8_t* r1 = img.ptr<std::uint8_t>(iy + 1) + 3 * ix;
  cv::Vec3f out;
  for (int c = 0; c < 3; ++c) {
    const float a = r0[c] + (r0[c + 3] - r0[c]) * fx;
    const float b = r1[c] + (r1[c + 3] - r1[c]) * fx;
    out[c] = a + (b - a) * fy;
  }
  return out;
}

class MipTexture {
 public:
  static constexpr int kMaxLevels = 8;
  // Level choice relative to log2(footprint). Trilinear filtering at the
  // footprint's own level blurs about twice as much as a camera pixel
  // integrating over that footprint (the level's box plus the bilinear tent
  // plus the blend towards the next level); -0.75 matched a 4x4 supersampled
  // render best at 2-5 m (face RMS error 0.7-2.3 grey levels against 1.7-6.4
  // for plain bilinear sampling and 2.2-5.0 unbiased).
  static constexpr float kLodBias = -0.75f;

  MipTexture() = default;
  // Level 0 is `bgr` (CV_8UC3, copied); each next level averages 2x2 texels
  // of the previous (cv::resize INTER_AREA), while both sides stay even and
  // >= 4 texels.
  explicit MipTexture(const cv::Mat& bgr);

  bool empty() const noexcept { return n_ == 0; }
  int cols() const noexcept { return levels_[0].cols; }
  int rows() const noexcept { return levels_[0].rows; }
  int levels() const noexcept { return n_; }
  const cv::Mat& level(int i) const noexcept { return levels_[static_cast<std::size_t>(i)]; }

  // (x, y) in level-0 texels (centres at integers); `footprint` is the
  // pixel's size in level-0 texels (its longer axis). Texel i of level k
  // covers level-0 texels [i 2^k, (i + 1) 2^k), so level k is addressed at
  // (x + 0.5) / 2^k - 0.5. Allocation-free.
  cv::Vec3f sample(float x, float y, float footprint) const noexcept {
    const float lod = footprint > 0 ? std::log2(footprint) + kLodBias : 0.f;
    if (!(lod > 0) || n_ == 1) return bilinear3(levels_[0], x, y);
    const float top = static_cast<float>(n_ - 1);
    const float l = std::min(lod, top);
    const int k = std::min(static_cast<int>(l), n_ - 2);
    const float w = l - static_cast<float>(k);
    const float s0 = std::ldexp(1.f, -k), s1 = s0 * 0.5f;
    const auto& lk = levels_[static_cast<std::size_t>(k)];
    const auto& lk1 = levels_[static_cast<std::size_t>(k + 1)];
    const cv::Vec3f a = bilinear3(lk, (x + 0.5f) * s0 - 0.5f, (y + 0.5f) * s0 - 0.5f);
    const cv::Vec3f b = bilinear3(lk1, (x + 0.5f) * s1 - 0.5f, (y + 0.5f) * s1 - 0.5f);
    return a + (b - a) * w;
  }

 private:
  std::array<cv::Mat, kMaxLevels> levels_{};
  int n_ = 0;
};

}  // namespace rapport::drivers::synthetic
