// The stereo rig's heading (scenario camera.pan): the per-frame rotation of
// every ray about the vertical through the reference camera, and the
// projection of world boxes into the turned camera.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "renderer.hpp"

namespace rapport::drivers::synthetic {

void Renderer::set_pan(double deg) noexcept {
  // Exactly 0 keeps the axis-aligned rays (a, 1 and no products), so a scenario
  // without pan renders the very same floats as before pan existed.
  panned_ = deg != 0;
  const double th = deg * std::numbers::pi / 180;
  pan_c_ = panned_ ? static_cast<float>(std::cos(th)) : 1.f;
  pan_s_ = panned_ ? static_cast<float>(std::sin(th)) : 0.f;
  pan_R_ = cv::Matx33f(pan_c_, 0, pan_s_, 0, 1, 0, -pan_s_, 0, pan_c_);
  for (std::size_t u = 0; u < ray_a_.size(); ++u) {
    const float a = ray_a_[u];
    ray_x_[u] = panned_ ? pan_c_ * a + pan_s_ : a;
    ray_z_[u] = panned_ ? pan_c_ - pan_s_ * a : 1.f;
  }
}

cv::Rect Renderer::project_bounds(const cv::Vec3f& lo, const cv::Vec3f& hi, const cv::Vec3f& o) const noexcept {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::array<cv::Vec3f, 8> q;  // the corners in the camera frame
  float zmin = kInf, zmax = -kInf;
  for (int k = 0; k < 8; ++k) {
    const cv::Vec3f p((k & 1) ? hi[0] : lo[0], (k & 2) ? hi[1] : lo[1], (k & 4) ? hi[2] : lo[2]);
    q[static_cast<std::size_t>(k)] = to_camera(p - o);
    zmin = std::min(zmin, q[static_cast<std::size_t>(k)][2]);
    zmax = std::max(zmax, q[static_cast<std::size_t>(k)][2]);
  }
  if (zmax < 0.02f) return {};              // wholly behind the camera
  if (zmin < 0.02f) return {0, 0, w_, h_};  // straddles it: test every pixel
  float umin = kInf, umax = -kInf, vmin = kInf, vmax = -kInf;
  for (const cv::Vec3f& c : q) {
    const float u = cx_ + fx_ * c[0] / c[2], v = cy_ - fy_ * c[1] / c[2];
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    vmin = std::min(vmin, v);
    vmax = std::max(vmax, v);
  }
  const int x0 = std::max(0, static_cast<int>(std::floor(umin)) - 1);
  const int y0 = std::max(0, static_cast<int>(std::floor(vmin)) - 1);
  const int x1 = std::min(w_, static_cast<int>(std::ceil(umax)) + 2);
  const int y1 = std::min(h_, static_cast<int>(std::ceil(vmax)) + 2);
  if (x1 <= x0 || y1 <= y0) return {};
  return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace rapport::drivers::synthetic
