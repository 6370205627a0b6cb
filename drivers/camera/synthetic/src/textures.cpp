#include "textures.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

namespace rapport::drivers::synthetic {

cv::Mat make_detail_tile(std::uint64_t seed) {
  cv::Mat acc(kTileSize, kTileSize, CV_32F, cv::Scalar(0));
  // Periods from 3 to 48 texels: the fine octaves give block matching texture
  // at any distance in the room, the coarse ones break up repetition.
  const int periods[] = {3, 6, 12, 24, 48};
  const float weights[] = {1.0f, 0.9f, 0.7f, 0.5f, 0.35f};
  for (int o = 0; o < 5; ++o) {
    const int p = periods[o];
    const int n = (kTileSize + p - 1) / p;  // grid cells; wraps at kTileSize
    auto g = [&](int i, int j) {
      const std::uint64_t h = mix64(seed ^ mix64(static_cast<std::uint64_t>(o) * 1000003u +
                                                 static_cast<std::uint64_t>((i % n) * 4099 + (j % n))));
      return static_cast<float>(unit01(h)) - 0.5f;
    };
    for (int y = 0; y < kTileSize; ++y) {
      const float fy = static_cast<float>(y) * static_cast<float>(n) / kTileSize;
      const int j0 = static_cast<int>(fy);
      float ty = fy - static_cast<float>(j0);
      ty = ty * ty * (3 - 2 * ty);
      float* row = acc.ptr<float>(y);
      for (int x = 0; x < kTileSize; ++x) {
        const float fx = static_cast<float>(x) * static_cast<float>(n) / kTileSize;
        const int i0 = static_cast<int>(fx);
        float tx = fx - static_cast<float>(i0);
        tx = tx * tx * (3 - 2 * tx);
        const float a = g(i0, j0) + (g(i0 + 1, j0) - g(i0, j0)) * tx;
        const float b = g(i0, j0 + 1) + (g(i0 + 1, j0 + 1) - g(i0, j0 + 1)) * tx;
        row[x] += weights[o] * (a + (b - a) * ty);
      }
    }
  }
  cv::Scalar mean, stddev;
  cv::meanStdDev(acc, mean, stddev);
  cv::Mat out;
  acc.convertTo(out, CV_8U, 55.0 / std::max(1e-6, stddev[0]), 128.0 - 55.0 * mean[0] / std::max(1e-6, stddev[0]));
  return out;
}

cv::Vec3f skin_bgr(int tone) noexcept {
  static const cv::Vec3f tones[6] = {{170, 190, 235}, {140, 170, 225}, {115, 150, 205},
                                     {90, 125, 175},  {70, 100, 145},  {62, 88, 130}};
  return tones[std::clamp(tone, 0, 5)];
}

}  // namespace rapport::drivers::synthetic
