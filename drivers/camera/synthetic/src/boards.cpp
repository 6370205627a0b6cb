// The synthetic world's chessboards (scenario [[board]]): where each pixel's
// ray meets one, and the squares' albedo there.
#include <algorithm>
#include <cmath>

#include "renderer.hpp"

namespace rapport::drivers::synthetic {

void Renderer::trace_boards(const cv::Vec3f& o) noexcept {
  for (std::size_t k = 0; k < boards_.size(); ++k) {
    const Board& bd = boards_[k];
    cv::Vec3f lo = bd.c, hi = bd.c;
    for (const float sx : {-1.f, 1.f}) {
      for (const float sy : {-1.f, 1.f}) {
        const cv::Vec3f corner = bd.c + bd.ex * (sx * bd.half_w) + bd.ey * (sy * bd.half_h);
        for (int i = 0; i < 3; ++i) {
          lo[i] = std::min(lo[i], corner[i]);
          hi[i] = std::max(hi[i], corner[i]);
        }
      }
    }
    const cv::Rect r = project_bounds(lo, hi, o);
    const float num = bd.n.dot(bd.c - o);
    for (int v = r.y; v < r.y + r.height; ++v) {
      const float b = ray_b_[static_cast<std::size_t>(v)];
      float* z = zbuf_.ptr<float>(v);
      auto* id = idbuf_.ptr<std::uint16_t>(v);
      for (int u = r.x; u < r.x + r.width; ++u) {
        const cv::Vec3f d(ray_x_[static_cast<std::size_t>(u)], b, ray_z_[static_cast<std::size_t>(u)]);
        const float den = bd.n.dot(d);
        if (std::abs(den) < 1e-6f) continue;
        const float t = num / den;
        if (t <= 1e-3f || t >= z[u]) continue;
        const cv::Vec3f rel = o + d * t - bd.c;
        if (std::abs(rel.dot(bd.ex)) > bd.half_w || std::abs(rel.dot(bd.ey)) > bd.half_h) continue;
        z[u] = t;
        id[u] = static_cast<std::uint16_t>(kBoardBase + k);
      }
    }
  }
}

float Renderer::board_albedo(const Board& b, float s, float q, float fp) noexcept {
  constexpr float kBlack = 25.f, kWhite = 230.f;
  // In squares from the top-left corner of the squares (the margin is
  // outside [0, cols) x [0, rows)).
  const float x = (s + b.half_w) / b.square - 1.f, y = (b.half_h - q) / b.square - 1.f;
  const auto tone = [&b](int i, int j) {
    if (i < 0 || j < 0 || i >= b.cols || j >= b.rows) return kWhite;
    return (i + j) % 2 == 0 ? kBlack : kWhite;
  };
  // The nearest edge in each direction, and how much of the footprint lies
  // on its far side.
  const float ex = std::round(x), ey = std::round(y);
  const float half = 0.5f * fp / b.square;
  const float wx = std::clamp(0.5f + (x - ex) / (2 * half), 0.f, 1.f);
  const float wy = std::clamp(0.5f + (y - ey) / (2 * half), 0.f, 1.f);
  const int i = static_cast<int>(ex), j = static_cast<int>(ey);
  return wx * wy * tone(i, j) + (1 - wx) * wy * tone(i - 1, j) + wx * (1 - wy) * tone(i, j - 1) +
         (1 - wx) * (1 - wy) * tone(i - 1, j - 1);
}

}  // namespace rapport::drivers::synthetic
