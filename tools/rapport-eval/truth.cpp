#include "truth.hpp"

#include <algorithm>
#include <cmath>

namespace rapport::eval {

double iou(const cv::Rect& a, const cv::Rect& b) noexcept {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

int band_of(float d) noexcept {
  if (!std::isfinite(d)) return -1;
  for (std::size_t i = 0; i < kBands.size(); ++i)
    if (d >= kBands[i].lo && d < kBands[i].hi) return static_cast<int>(i);
  return -1;
}

SeenPose seen_pose(const hal::PersonTruth& t) noexcept {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  // x right, y down, z forward
  const double x = static_cast<double>(t.head_m[0]), y = static_cast<double>(t.head_m[1]),
               z = static_cast<double>(t.head_m[2]);
  // + yaw turns to the person's left, the camera's right (+x): facing the
  // camera from x > 0 takes a turn of -atan(x / z).
  const double yaw = static_cast<double>(t.yaw_deg) + std::atan2(x, z) * kDeg;
  // + pitch looks up: a head above the camera (y < 0) that looks level
  // shows the camera its face from below, as if looking up.
  const double pitch = static_cast<double>(t.pitch_deg) + std::atan2(-y, std::hypot(x, z)) * kDeg;
  return {yaw, pitch};
}

int person_at(cv::Point2f head_px, const hal::FrameTruth& truth) noexcept {
  int best = -1;
  float best_d = 0.f;
  for (int i = 0; i < truth.count; ++i) {
    const hal::PersonTruth& t = truth.people[static_cast<std::size_t>(i)];
    if (!t.in_view) continue;
    const float d = std::hypot(head_px.x - t.head_px.x, head_px.y - t.head_px.y);
    if (d <= std::max(kMinMatchPx, 0.5f * static_cast<float>(t.face_rect.width)) && (best < 0 || d < best_d)) {
      best = i;
      best_d = d;
    }
  }
  return best;
}

std::vector<FaceTruth> faces_in(const hal::FrameTruth& truth, const hal::StereoCalibration& calib) {
  std::vector<FaceTruth> out;
  for (int i = 0; i < truth.count; ++i) {
    const hal::PersonTruth& p = truth.people[static_cast<std::size_t>(i)];
    if (!p.in_view || p.face_rect.area() == 0) continue;
    FaceTruth f;
    f.person = i;
    f.rect = p.face_rect;
    f.distance_m = p.distance_m;
    f.frontal = std::fabs(p.yaw_deg) <= 30.f && std::fabs(p.pitch_deg) <= 30.f;
    // The renderer clips the rectangle to the image; its full size follows
    // from the depth (0.17 x 0.21 m at the face's surface).
    const float zs = std::max(0.05f, p.head_m[2] - 0.11f);
    const float full = static_cast<float>(calib.fx) * 0.17f / zs * static_cast<float>(calib.fy) * 0.21f / zs;
    f.in_image = std::min(1.f, static_cast<float>(p.face_rect.area()) / full);
    // The face's surface lies 0.11 m (half a head) in front of the head
    // centre; anything much nearer in its rectangle is an occluder.
    const float z_face = p.head_m[2] - 0.11f;
    int own = 0, n = 0;
    if (!truth.depth_m.empty()) {
      const cv::Rect r = p.face_rect & cv::Rect(0, 0, truth.depth_m.cols, truth.depth_m.rows);
      for (int y = r.y; y < r.y + r.height; ++y)
        for (int x = r.x; x < r.x + r.width; ++x) {
          const float z = truth.depth_m.at<float>(y, x);
          ++n;
          own += std::isfinite(z) && std::fabs(z - z_face) < 0.15f;
        }
    }
    f.face_visible = n ? static_cast<float>(own) / static_cast<float>(n) : 0.f;
    out.push_back(f);
  }
  return out;
}

void play_controller(const hal::FrameTruth& truth, perception::PeopleDetector& det) noexcept {
  det.set_moving(truth.camera_pan_rate_dps != 0.f);
}

std::vector<cv::Rect> face_poster_rects(const drivers::synthetic::Scenario& sc, const hal::StereoCalibration& calib,
                                        float pan_deg) {
  using drivers::synthetic::PosterKind;
  using drivers::synthetic::Wall;
  std::vector<cv::Rect> out;
  const double cam_y = sc.camera.height_m;
  const cv::Rect image(0, 0, calib.image_size.width, calib.image_size.height);
  for (const auto& po : sc.posters) {
    if (po.kind != PosterKind::Face) continue;
    // Corners in the world (x right, y up, z forward), then the camera frame
    // (x right, y down), projected.
    double u0 = po.u - po.width / 2, u1 = po.u + po.width / 2;
    double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
    bool visible = true;
    for (double u : {u0, u1})
      for (double y : {po.y - po.height / 2, po.y + po.height / 2}) {
        double X = 0, Z = 0;
        switch (po.wall) {
          case Wall::Back:
            X = u;
            Z = sc.room.depth_m;
            break;
          case Wall::Left:
            X = -sc.room.width_m / 2;
            Z = u;
            break;
          case Wall::Right:
            X = sc.room.width_m / 2;
            Z = u;
            break;
        }
        // Into the panned camera's frame: its forward axis is (sin, 0, cos).
        const double pan = static_cast<double>(pan_deg) * M_PI / 180.0;
        const double Xw = X, Zw = Z;
        X = Xw * std::cos(pan) - Zw * std::sin(pan);
        Z = Xw * std::sin(pan) + Zw * std::cos(pan);
        if (Z <= 0.05) visible = false;
        const double Y = cam_y - y;
        const double px = calib.cx + calib.fx * X / Z, py = calib.cy + calib.fy * Y / Z;
        umin = std::min(umin, px);
        umax = std::max(umax, px);
        vmin = std::min(vmin, py);
        vmax = std::max(vmax, py);
      }
    if (!visible) continue;
    const cv::Rect r = cv::Rect(cv::Point(static_cast<int>(std::floor(umin)), static_cast<int>(std::floor(vmin))),
                                cv::Point(static_cast<int>(std::ceil(umax)), static_cast<int>(std::ceil(vmax)))) &
                       image;
    if (r.area() > 0) out.push_back(r);
  }
  return out;
}

int match_person(const cv::Rect& d, const hal::FrameTruth& truth) {
  int best = -1;
  double best_iou = 0.0;
  const cv::Point c(d.x + d.width / 2, d.y + d.height / 2);
  for (int i = 0; i < truth.count; ++i) {
    const hal::PersonTruth& p = truth.people[static_cast<std::size_t>(i)];
    if (!p.in_view || p.face_rect.area() == 0) continue;
    const double o = iou(d, p.face_rect);
    const bool centred = p.face_rect.contains(c);
    if ((o >= 0.25 || centred) && (best < 0 || o > best_iou)) {
      best = i;
      best_iou = o;
    }
  }
  return best;
}

}  // namespace rapport::eval
