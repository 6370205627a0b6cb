// Surface albedo of the synthetic world: room, posters, people (the
// Renderer's per-pixel shading, split from renderer.cpp).
#include <algorithm>
#include <cmath>

#include "renderer.hpp"
#include "textures.hpp"

namespace rapport::drivers::synthetic {

namespace {

// Texel pitch of a face texture on the head: the texture spans the head's
// width and height (orthographic front view), texel centres at both ends.
constexpr float kFaceTexelM = std::max(2 * kHeadR[0] / (kFaceW - 1), 2 * kHeadR[1] / (kFaceH - 1));

// Shading normals on the face are bent towards the head's forward axis:
// the face textures carry their own shading (sockets, nose, real
// photographs), and the bare ellipsoid's lower half faces the floor, which
// would darken cheeks and mouth below the eyes and invert the eye-band
// contrast a face detector looks for. Near the silhouette the true normal
// returns, so the head still reads as round.
constexpr float kFaceFlatten = 0.3f;

}  // namespace

float Renderer::detail(float x_m, float y_m, float texel_m, int salt) const noexcept {
  const float x = x_m / texel_m + static_cast<float>(salt * 71), y = y_m / texel_m + static_cast<float>(salt * 113);
  const float flx = std::floor(x), fly = std::floor(y);
  const int ix = static_cast<int>(flx), iy = static_cast<int>(fly);
  const float fx = x - flx, fy = y - fly;
  constexpr int m = kTileSize - 1;
  const std::uint8_t* r0 = tile_.ptr<std::uint8_t>(iy & m);
  const std::uint8_t* r1 = tile_.ptr<std::uint8_t>((iy + 1) & m);
  const float a = r0[ix & m] + (r0[(ix + 1) & m] - r0[ix & m]) * fx;
  const float b = r1[ix & m] + (r1[(ix + 1) & m] - r1[ix & m]) * fx;
  return (a + (b - a) * fy - 128.f) * (1.f / 128.f);  // ~[-1, 1], sd 0.43
}

cv::Vec3f Renderer::shade_room(int face, const cv::Vec3f& p, float px_m, float a) const noexcept {
  const RoomSpec& room = sc_->room;
  const auto k = static_cast<float>(room.texture_contrast);
  float u = 0, y = p[1];
  switch (face) {
    case kFloor: return room.floor_bgr * (1 + k * detail(p[0], p[2], 0.012f, 1));
    case kCeiling: return room.ceiling_bgr * (1 + 0.5f * k * detail(p[0], p[2], 0.02f, 2));
    case kBack: u = p[0]; break;
    default: u = p[2]; break;
  }
  const Wall wall = face == kBack ? Wall::Back : face == kLeftWall ? Wall::Left : Wall::Right;
  for (std::size_t i = 0; i < sc_->posters.size(); ++i) {
    const PosterSpec& po = sc_->posters[i];
    if (po.wall != wall) continue;
    const auto pu = static_cast<float>((static_cast<double>(u) - po.u) / po.width + 0.5);   // 0..1 left to right
    const auto pv = static_cast<float>((po.y - static_cast<double>(y)) / po.height + 0.5);  // 0..1 top to bottom
    if (pu < 0 || pu >= 1 || pv < 0 || pv >= 1) continue;
    // Side walls are seen edge-on: +z runs left-to-right on the left wall.
    const float s = face == kRightWall ? 1 - pu : pu;
    switch (po.kind) {
      case PosterKind::Skin: return skin_bgr(po.skin_tone) * (1 + 0.2f * detail(u, y, 0.006f, 7));
      case PosterKind::Pattern: return po.bgr * (1 + 0.8f * detail(u, y, 0.008f, 8));
      case PosterKind::Face: {
        const float es = 2 * s - 1, et = 2 * pv - 1;
        if (es * es + et * et > 1) return po.bgr * (1 + 0.3f * detail(u, y, 0.006f, 9));
        const MipTexture& tex = poster_faces_[i];
        // A pixel spans px_m / |a| along a wall the ray meets obliquely (on a
        // side wall z = x / a). The back wall of a level camera has a == 1.
        const float along = px_m / std::max(std::abs(a), 0.05f);
        const float fp = std::max(along * static_cast<float>(tex.cols() - 1) / static_cast<float>(po.width),
                                  px_m * static_cast<float>(tex.rows() - 1) / static_cast<float>(po.height));
        return tex.sample(s * static_cast<float>(tex.cols() - 1), pv * static_cast<float>(tex.rows() - 1), fp);
      }
    }
  }
  return room.wall_bgr * (1 + k * detail(u, y, 0.010f, 3 + face));
}

cv::Vec3f Renderer::shade_ellipsoid(const Ellipsoid& e, const cv::Vec3f& l, const cv::Vec3f& dp, float px_m,
                                    cv::Vec3f& n) const noexcept {
  const PersonSpec& spec = sc_->people[static_cast<std::size_t>(e.person)];
  const float sx = l[0] * e.r[0], sy = l[1] * e.r[1];  // metres on the local x-y plane
  switch (e.part) {
    case Part::Head: {
      if (l[2] < 0) {  // front hemisphere: the face texture, orthographically
        const auto pi = static_cast<std::size_t>(e.person);
        const MipTexture& f = faces_[2 * pi + (poses_[pi].smile ? 1 : 0)];
        // The texture is projected along the head's z axis: a pixel covers
        // px_m of it head-on, stretched by 1 / cos(view, head axis) when the
        // head turns (R^T ray = dp .* r; the world ray has z = 1).
        const float along_z = std::abs(dp[2] * e.r[2]);
        const float ray_len = std::sqrt(dp[0] * dp[0] * e.r[0] * e.r[0] + dp[1] * dp[1] * e.r[1] * e.r[1] +
                                        along_z * along_z);
        const float cos_view = std::max(0.25f, along_z / ray_len);
        const float k = 1 - (1 - kFaceFlatten) * std::min(1.f, -2 * l[2]);
        n = cv::normalize(e.R * cv::Vec3f(k * l[0] / e.r[0], k * l[1] / e.r[1], l[2] / e.r[2]));
        return f.sample((l[0] + 1) * 0.5f * static_cast<float>(f.cols() - 1),
                        (1 - l[1]) * 0.5f * static_cast<float>(f.rows() - 1), px_m / (kFaceTexelM * cos_view));
      }
      return spec.hair_bgr * (1 + 0.5f * detail(sx + l[2] * 0.1f, sy, 0.004f, 20));
    }
    case Part::Torso: return spec.shirt_bgr * (1 + 0.45f * detail(sx + l[2] * e.r[2], sy, 0.007f, 21 + e.person));
    case Part::ArmL:
    case Part::ArmR: return spec.shirt_bgr * (0.85f + 0.4f * detail(sx + l[2] * e.r[2], sy, 0.007f, 27));
    case Part::LegL:
    case Part::LegR: return spec.trousers_bgr * (1 + 0.45f * detail(sx + l[2] * e.r[2], sy, 0.008f, 28));
  }
  return {};
}

}  // namespace rapport::drivers::synthetic
