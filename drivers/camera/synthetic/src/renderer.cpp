#include "renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "textures.hpp"

namespace rapport::drivers::synthetic {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kPi = std::numbers::pi_v<float>;
constexpr float deg2rad(float d) { return d * kPi / 180.f; }
constexpr int kNoiseBits = 18;

constexpr float kArmHalfLen = 0.31f, kArmR = 0.055f;

cv::Matx33f rot_y(float b) {
  const float c = std::cos(b), s = std::sin(b);
  return {c, 0, s, 0, 1, 0, -s, 0, c};
}
cv::Matx33f rot_x(float a) {
  const float c = std::cos(a), s = std::sin(a);
  return {1, 0, 0, 0, c, -s, 0, s, c};
}

cv::Matx33f rot_z(float g) {
  const float c = std::cos(g), s = std::sin(g);
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}
// Rotation whose local y axis is `dir` (unit).
cv::Matx33f along(const cv::Vec3f& dir) {
  const cv::Vec3f helper = std::abs(dir[2]) < 0.9f ? cv::Vec3f(0, 0, 1) : cv::Vec3f(1, 0, 0);
  const cv::Vec3f x = cv::normalize(helper.cross(dir));
  const cv::Vec3f z = x.cross(dir);
  return {x[0], dir[0], z[0], x[1], dir[1], z[1], x[2], dir[2], z[2]};
}

cv::Vec3f arm_direction(hal::ArmState s, float side, double t) {
  switch (s) {
    case hal::ArmState::Down: return cv::normalize(cv::Vec3f(side * 0.15f, -1, 0));
    case hal::ArmState::Raised: return cv::normalize(cv::Vec3f(side * 0.30f, 1, 0));
    case hal::ArmState::Extended: return cv::normalize(cv::Vec3f(side * 0.05f, 0.05f, -1));
    case hal::ArmState::Waving: {
      const float a = deg2rad(40.f + 30.f * static_cast<float>(std::sin(2 * std::numbers::pi * 1.5 * t)));
      return cv::normalize(cv::Vec3f(side * std::sin(a), std::cos(a), -0.15f));
    }
  }
  return {0, -1, 0};
}

}  // namespace

PersonPose evaluate_pose(const PersonSpec& p, double t) noexcept {
  PersonPose q;
  const cv::Point2d xz = sample(p.path, t, cv::Point2d(0, 2.5));
  const auto hh = static_cast<float>(p.head_height_m);
  q.head = {static_cast<float>(xz.x), hh, static_cast<float>(xz.y)};
  q.torso = q.head - cv::Vec3f(0, kHeadToTorso, 0);
  q.yaw_deg = static_cast<float>(sample(p.yaw_deg, t, 0.0));
  q.pitch_deg = static_cast<float>(sample(p.pitch_deg, t, 0.0));
  q.motion = sample_step(p.motion, t, hal::HeadMotion::None);
  if (q.motion == hal::HeadMotion::Nod)
    q.pitch_deg += static_cast<float>(15.0 * std::sin(2 * std::numbers::pi * 1.6 * t));
  if (q.motion == hal::HeadMotion::Shake)
    q.yaw_deg += static_cast<float>(25.0 * std::sin(2 * std::numbers::pi * 1.3 * t));
  q.smile = sample_step(p.smile, t, false);
  q.left = sample_step(p.left_arm, t, hal::ArmState::Down);
  q.right = sample_step(p.right_arm, t, hal::ArmState::Down);
  return q;
}

Result<std::unique_ptr<Renderer>> Renderer::create(const Scenario& sc, std::uint64_t seed) {
  std::unique_ptr<Renderer> r(new Renderer());
  r->sc_ = &sc;
  const auto calib = sc.camera.calibration();
  r->w_ = calib.image_size.width;
  r->h_ = calib.image_size.height;
  r->fx_ = static_cast<float>(calib.fx);
  r->fy_ = static_cast<float>(calib.fy);
  r->cx_ = static_cast<float>(calib.cx);
  r->cy_ = static_cast<float>(calib.cy);
  r->baseline_ = static_cast<float>(calib.baseline_m);
  r->cam_h_ = static_cast<float>(sc.camera.height_m);
  r->ray_a_.resize(static_cast<std::size_t>(r->w_));
  r->ray_b_.resize(static_cast<std::size_t>(r->h_));
  r->ray_x_.resize(static_cast<std::size_t>(r->w_));
  r->ray_z_.resize(static_cast<std::size_t>(r->w_));
  for (int u = 0; u < r->w_; ++u) r->ray_a_[static_cast<std::size_t>(u)] = (static_cast<float>(u) - r->cx_) / r->fx_;
  for (int v = 0; v < r->h_; ++v) r->ray_b_[static_cast<std::size_t>(v)] = -(static_cast<float>(v) - r->cy_) / r->fy_;
  r->zbuf_.create(r->h_, r->w_, CV_32F);
  r->idbuf_.create(r->h_, r->w_, CV_16U);
  r->maskbuf_.create(r->h_, r->w_, CV_8U);
  // Textures, faces and noise all derive from the one seed in use.
  r->tile_ = make_detail_tile(mix64(seed ^ 0x7E47ull));
  r->noise_.resize(std::size_t{1} << kNoiseBits);
  const auto sigma = static_cast<float>(sc.camera.noise_sigma);
  for (std::size_t i = 0; i < r->noise_.size(); i += 2) {
    const double u1 = std::max(1e-12, unit01(mix64(seed * 31 + i)));
    const double u2 = unit01(mix64(seed * 37 + i + 1));
    const double m = std::sqrt(-2 * std::log(u1));
    r->noise_[i] = sigma * static_cast<float>(m * std::cos(2 * std::numbers::pi * u2));
    r->noise_[i + 1] = sigma * static_cast<float>(m * std::sin(2 * std::numbers::pi * u2));
  }
  // Faces keep their mip pyramids: built once here, sampled per pixel.
  for (const auto& p : sc.people) {
    const std::uint64_t ps = mix64(seed ^ static_cast<std::uint64_t>(p.id) * 7919u);
    for (bool smile : {false, true}) {
      if (sc.faces.source == FaceSource::Genki) {
        auto f = make_genki_face(sc.faces.dir, smile, p.hair_bgr, ps + (smile ? 1u : 0u));
        if (!f) return f.status();
        r->faces_.emplace_back(f.value());
      } else {
        r->faces_.emplace_back(make_procedural_face(skin_bgr(p.skin_tone), p.hair_bgr, smile, ps));
      }
    }
  }
  for (std::size_t i = 0; i < sc.posters.size(); ++i) {
    const PosterSpec& po = sc.posters[i];
    if (po.kind != PosterKind::Face) {
      r->poster_faces_.emplace_back();
      continue;
    }
    // Printed faces come from the people's face source unless the poster
    // says otherwise: a GENKI crowd next to cartoon posters would make the
    // posters trivially rejectable.
    const cv::Vec3f hair(40, 45, 60);
    const std::uint64_t s = mix64(seed ^ (0xF0CEull + i));
    if (po.face_source.value_or(sc.faces.source) == FaceSource::Genki) {
      auto f = make_genki_face(sc.faces.dir, po.smile, hair, s);
      if (!f) return f.status();
      r->poster_faces_.emplace_back(f.value());
    } else {
      r->poster_faces_.emplace_back(make_procedural_face(skin_bgr(po.skin_tone), hair, po.smile, seed));
    }
  }
  for (const auto& b : sc.furniture) {
    r->boxes_.push_back({cv::Vec3f(static_cast<float>(b.x - b.width / 2), static_cast<float>(b.bottom),
                                   static_cast<float>(b.z - b.depth / 2)),
                         cv::Vec3f(static_cast<float>(b.x + b.width / 2), static_cast<float>(b.bottom + b.height),
                                   static_cast<float>(b.z + b.depth / 2)),
                         b.bgr});
  }
  for (const BoardSpec& b : sc.boards) {
    Board bd;
    bd.square = static_cast<float>(b.square_m);
    bd.cols = b.cols;
    bd.rows = b.rows;
    bd.half_w = static_cast<float>((b.cols + 2) * b.square_m / 2);
    bd.half_h = static_cast<float>((b.rows + 2) * b.square_m / 2);
    r->boards_.push_back(bd);
  }
  r->noise_seed_ = mix64(seed ^ 0x5eedull);
  r->light_ = cv::normalize(cv::Vec3f(-0.35f, 0.8f, -0.5f));
  return r;
}

void Renderer::build_scene(double t) noexcept {
  for (std::size_t i = 0; i < boards_.size(); ++i) {
    const BoardSpec& spec = sc_->boards[i];
    const BoardPose q = sample_step(spec.pose, t, BoardPose{});
    const cv::Matx33f R = rot_y(-deg2rad(static_cast<float>(q.yaw))) * rot_x(deg2rad(static_cast<float>(q.pitch))) *
                          rot_z(deg2rad(static_cast<float>(q.roll)));
    Board& b = boards_[i];
    b.c = cv::Vec3f(q.centre);
    b.ex = R * cv::Vec3f(1, 0, 0);
    b.ey = R * cv::Vec3f(0, 1, 0);
    b.n = R * cv::Vec3f(0, 0, -1);
  }
  n_ell_ = 0;
  const int n = std::min<int>(static_cast<int>(sc_->people.size()), hal::kMaxTruthPeople);
  auto add = [&](const cv::Vec3f& c, const cv::Vec3f& r, const cv::Matx33f& R, int person, Part part) {
    Ellipsoid& e = ell_[static_cast<std::size_t>(n_ell_++)];
    e.c = c;
    e.r = r;
    e.R = R;
    const cv::Matx33f inv_r(1 / r[0], 0, 0, 0, 1 / r[1], 0, 0, 0, 1 / r[2]);
    e.M = inv_r * R.t();
    e.person = person;
    e.part = part;
  };
  for (int i = 0; i < n; ++i) {
    const PersonPose q = evaluate_pose(sc_->people[static_cast<std::size_t>(i)], t);
    poses_[static_cast<std::size_t>(i)] = q;
    head_index_[static_cast<std::size_t>(i)] = n_ell_;  // the torso follows at n_ell_ + 1
    add(q.head, {kHeadR[0], kHeadR[1], kHeadR[2]}, rot_y(-deg2rad(q.yaw_deg)) * rot_x(deg2rad(q.pitch_deg)), i,
        Part::Head);
    add(q.torso, {kTorsoR[0], kTorsoR[1], kTorsoR[2]}, cv::Matx33f::eye(), i, Part::Torso);
    // The person faces the camera: their left (+1) is the camera's right (+x).
    for (float side : {1.f, -1.f}) {
      const cv::Vec3f dir = arm_direction(side > 0 ? q.left : q.right, side, t);
      const cv::Vec3f shoulder = q.torso + cv::Vec3f(side * 0.19f, 0.22f, 0);
      // The arm's ellipsoid starts 8 cm inside the shoulder: its tapering end
      // then overlaps the torso, so a raised arm stays joined to the body in
      // the image as a real one does.
      add(shoulder + dir * (kArmHalfLen - 0.08f), {kArmR, kArmHalfLen, kArmR}, along(dir), i,
          side > 0 ? Part::ArmL : Part::ArmR);
    }
    const float hip = q.torso[1] - 0.22f;
    if (hip > 0.2f) {
      for (float side : {1.f, -1.f}) {
        add({q.torso[0] + side * 0.09f, hip / 2, q.torso[2]}, {0.075f, hip / 2 + 0.02f, 0.085f}, cv::Matx33f::eye(), i,
            side > 0 ? Part::LegL : Part::LegR);
      }
    }
  }
}

void Renderer::render_view(const cv::Vec3f& o, cv::Mat& bgr, bool reference, float gain,
                           std::uint64_t noise_key) noexcept {
  const RoomSpec& room = sc_->room;
  const auto hw = static_cast<float>(room.width_m / 2), rh = static_cast<float>(room.height_m),
             rd = static_cast<float>(room.depth_m);
  // 1. The room (always hit from inside): nearest exit through a face. A ray
  // turned away from the back wall (dz <= 0) leaves through a side wall.
  const float t_back = rd - o[2];
  for (int v = 0; v < h_; ++v) {
    const float b = ray_b_[static_cast<std::size_t>(v)];
    float* z = zbuf_.ptr<float>(v);
    auto* id = idbuf_.ptr<std::uint16_t>(v);
    const float ty = b > 0 ? (rh - o[1]) / b : b < 0 ? -o[1] / b : kInf;
    const std::uint16_t fy = b > 0 ? kCeiling : kFloor;
    for (int u = 0; u < w_; ++u) {
      const float dx = ray_x_[static_cast<std::size_t>(u)], dz = ray_z_[static_cast<std::size_t>(u)];
      float t = dz > 0 ? t_back / dz : kInf;
      std::uint16_t f = kBack;
      const float tx = dx > 0 ? (hw - o[0]) / dx : dx < 0 ? (-hw - o[0]) / dx : kInf;
      if (tx < t) {
        t = tx;
        f = dx > 0 ? kRightWall : kLeftWall;
      }
      if (ty < t) {
        t = ty;
        f = fy;
      }
      z[u] = t;
      id[u] = f;
    }
  }
  // 2. Furniture: slab test inside each box's screen rectangle.
  for (std::size_t k = 0; k < boxes_.size(); ++k) {
    const Box& bx = boxes_[k];
    const cv::Rect r = project_bounds(bx.lo, bx.hi, o);
    for (int v = r.y; v < r.y + r.height; ++v) {
      const float b = ray_b_[static_cast<std::size_t>(v)];
      float* z = zbuf_.ptr<float>(v);
      auto* id = idbuf_.ptr<std::uint16_t>(v);
      const float bb = std::abs(b) < 1e-9f ? 1e-9f : b;
      float tyn = (bx.lo[1] - o[1]) / bb, tyf = (bx.hi[1] - o[1]) / bb;
      if (tyn > tyf) std::swap(tyn, tyf);
      const float zn = bx.lo[2] - o[2], zf = bx.hi[2] - o[2];
      for (int u = r.x; u < r.x + r.width; ++u) {
        float a = ray_x_[static_cast<std::size_t>(u)], c = ray_z_[static_cast<std::size_t>(u)];
        if (std::abs(a) < 1e-9f) a = 1e-9f;
        if (std::abs(c) < 1e-9f) c = 1e-9f;
        float txn = (bx.lo[0] - o[0]) / a, txf = (bx.hi[0] - o[0]) / a;
        if (txn > txf) std::swap(txn, txf);
        float tzn = zn / c, tzf = zf / c;  // c == 1 unpanned: exactly zn, zf
        if (tzn > tzf) std::swap(tzn, tzf);
        const float tn = std::max({txn, tyn, tzn}), tf = std::min({txf, tyf, tzf});
        if (tn <= tf && tn > 1e-3f && tn < z[u]) {
          z[u] = tn;
          id[u] = static_cast<std::uint16_t>(kBoxBase + k);
        }
      }
    }
  }
  // 2b. Boards: a ray-plane hit inside each board's rectangle.
  trace_boards(o);
  // 3. Ellipsoids (people). In the reference view also mark, per pixel, whose
  // head+torso projects there regardless of occlusion (visible_fraction).
  if (reference) std::memset(maskbuf_.data, 0, maskbuf_.total());  // continuous, made in create()
  for (int e = 0; e < n_ell_; ++e) {
    const Ellipsoid& el = ell_[static_cast<std::size_t>(e)];
    cv::Vec3f ext;
    for (int i = 0; i < 3; ++i)
      ext[i] = std::sqrt(std::pow(el.R(i, 0) * el.r[0], 2.f) + std::pow(el.R(i, 1) * el.r[1], 2.f) +
                         std::pow(el.R(i, 2) * el.r[2], 2.f));
    const cv::Rect r = project_bounds(el.c - ext, el.c + ext, o);
    const cv::Vec3f op = el.M * (o - el.c);
    op_[static_cast<std::size_t>(e)] = op;
    const float C = op.dot(op) - 1;
    // dp = M R (a, b, 1): the camera-frame ray's coefficients, by column.
    const cv::Matx33f MR = panned_ ? el.M * pan_R_ : el.M;
    const cv::Vec3f m0(MR(0, 0), MR(1, 0), MR(2, 0)), m1(MR(0, 1), MR(1, 1), MR(2, 1)),
        m2(MR(0, 2), MR(1, 2), MR(2, 2));
    const bool body = reference && (el.part == Part::Head || el.part == Part::Torso);
    const auto bit = static_cast<std::uint8_t>(1u << el.person);
    if (body) body_rect_[static_cast<std::size_t>(el.person)] |= r;
    for (int v = r.y; v < r.y + r.height; ++v) {
      const cv::Vec3f base = m1 * ray_b_[static_cast<std::size_t>(v)] + m2;
      float* z = zbuf_.ptr<float>(v);
      auto* id = idbuf_.ptr<std::uint16_t>(v);
      std::uint8_t* mask = maskbuf_.ptr<std::uint8_t>(v);
      for (int u = r.x; u < r.x + r.width; ++u) {
        const cv::Vec3f dp = base + m0 * ray_a_[static_cast<std::size_t>(u)];
        const float A = dp.dot(dp), B = op.dot(dp);
        const float disc = B * B - A * C;
        if (disc < 0) continue;
        const float t = (-B - std::sqrt(disc)) / A;
        if (t <= 1e-3f) continue;
        if (body) mask[u] |= bit;
        if (t < z[u]) {
          z[u] = t;
          id[u] = static_cast<std::uint16_t>(kEllBase + e);
        }
      }
    }
  }
  // 4. Shade each pixel once from its nearest hit; add gain and sensor noise.
  const auto ambient = static_cast<float>(sc_->lighting.ambient), diffuse = static_cast<float>(sc_->lighting.diffuse);
  constexpr std::size_t kMask = (std::size_t{1} << kNoiseBits) - 1;
  std::size_t ni = static_cast<std::size_t>(mix64(noise_key)) & kMask;
  const bool noisy = sc_->camera.noise_sigma > 0;
  const float inv_fx = 1 / fx_;  // pixel size per metre of depth (texture footprints)
  for (int v = 0; v < h_; ++v) {
    const float b = ray_b_[static_cast<std::size_t>(v)];
    const float* z = zbuf_.ptr<float>(v);
    const auto* id = idbuf_.ptr<std::uint16_t>(v);
    std::uint8_t* px = bgr.ptr<std::uint8_t>(v);
    for (int u = 0; u < w_; ++u, px += 3) {
      const cv::Vec3f d(ray_x_[static_cast<std::size_t>(u)], b, ray_z_[static_cast<std::size_t>(u)]);
      const cv::Vec3f p = o + d * z[u];
      cv::Vec3f albedo, n;
      const std::uint16_t k = id[u];
      if (k < kBoxBase) {
        albedo = shade_room(k, p, z[u] * inv_fx, k == kBack ? d[2] : d[0]);
        static const cv::Vec3f normals[5] = {{0, 1, 0}, {0, -1, 0}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}};
        n = normals[k];
      } else if (k >= kBoardBase && k < kEllBase) {
        const Board& bd = boards_[static_cast<std::size_t>(k - kBoardBase)];
        const cv::Vec3f rel = p - bd.c;
        // The footprint grows as the board turns from the ray.
        const float slant = std::max(std::abs(bd.n.dot(cv::normalize(d))), 0.2f);
        const float tone = board_albedo(bd, rel.dot(bd.ex), rel.dot(bd.ey), z[u] * inv_fx / slant);
        albedo = cv::Vec3f(tone, tone, tone);
        n = bd.n;
      } else if (k < kEllBase) {
        const Box& bx = boxes_[static_cast<std::size_t>(k - kBoxBase)];
        // The face hit is the slab plane the point lies on (closest).
        float best = kInf;
        int axis = 0;
        for (int i = 0; i < 3; ++i) {
          const float dl = std::abs(p[i] - bx.lo[i]), dh = std::abs(p[i] - bx.hi[i]);
          if (dl < best) {
            best = dl;
            axis = i;
            n = {};
            n[i] = -1;
          }
          if (dh < best) {
            best = dh;
            axis = i;
            n = {};
            n[i] = 1;
          }
        }
        const float s = p[axis == 0 ? 2 : 0], t = p[axis == 1 ? 2 : 1];
        albedo = bx.bgr * (1 + 0.5f * detail(s, t, 0.008f, 10 + static_cast<int>(k)));
      } else {
        const auto e = static_cast<std::size_t>(k - kEllBase);
        const Ellipsoid& el = ell_[e];
        const cv::Vec3f dp = el.M * d;
        const cv::Vec3f l = op_[e] + dp * z[u];
        n = cv::normalize(el.R * cv::Vec3f(l[0] / el.r[0], l[1] / el.r[1], l[2] / el.r[2]));
        albedo = shade_ellipsoid(el, l, dp, z[u] * inv_fx, n);
      }
      const float light = gain * (ambient + diffuse * std::max(0.f, n.dot(light_)));
      for (int c = 0; c < 3; ++c) {
        float val = albedo[c] * light;
        if (noisy) val += noise_[ni++ & kMask];
        px[c] = static_cast<std::uint8_t>(std::clamp(val + 0.5f, 0.f, 255.f));
      }
    }
  }
}

void Renderer::render(double t, std::uint64_t index, hal::StereoFrame& out) noexcept {
  build_scene(t);
  const float gain = static_cast<float>(sample(sc_->lighting.gain, t, 1.0));
  const double pan = sample(sc_->camera.pan_deg, t, 0.0);
  set_pan(pan);
  // Reference (right) camera at x = 0; the left one at x = -baseline along
  // the rig, which turns about the reference camera.
  const cv::Vec3f right_o(0, cam_h_, 0);
  const cv::Vec3f left_o = panned_ ? right_o + pan_R_ * cv::Vec3f(-baseline_, 0, 0) : cv::Vec3f(-baseline_, cam_h_, 0);
  render_view(left_o, out.left, false, gain, noise_seed_ ^ (index * 2 + 1));
  for (auto& r : body_rect_) r = {};
  render_view(right_o, out.right, true, gain, noise_seed_ ^ (index * 2));
  // Depth truth is the reference z-buffer (rays have unit camera z, so t == Z).
  zbuf_.copyTo(out.truth.depth_m);
  hal::FrameTruth& tr = out.truth;
  tr.valid = true;
  tr.camera_pan_deg = static_cast<float>(pan);
  tr.camera_pan_rate_dps = static_cast<float>(sample_rate(sc_->camera.pan_deg, t));
  tr.count = std::min<int>(static_cast<int>(sc_->people.size()), hal::kMaxTruthPeople);
  for (int i = 0; i < tr.count; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const PersonPose& q = poses_[si];
    hal::PersonTruth& pt = tr.people[si];
    pt.id = sc_->people[si].id;
    const cv::Vec3f w = to_camera(q.head - right_o);
    const cv::Vec3f hc(w[0], right_o[1] - q.head[1], w[2]);  // y down: not -w[1], which turns 0 into -0
    pt.head_m = hc;
    pt.distance_m = static_cast<float>(cv::norm(hc));
    pt.head_px = {cx_ + fx_ * hc[0] / hc[2], cy_ + fy_ * hc[1] / hc[2]};
    pt.in_view = hc[2] > 0.05f && pt.head_px.x >= 0 && pt.head_px.y >= 0 &&
                 pt.head_px.x <= static_cast<float>(w_ - 1) && pt.head_px.y <= static_cast<float>(h_ - 1);
    // Face rectangle: brow to chin (0.21 m) by 0.17 m, centred 4.5 cm below
    // the head centre, at the depth of the head's front surface.
    const float zf = std::max(0.05f, hc[2] - kHeadR[2]);
    const float fw = fx_ * 0.17f / zf, fh = fy_ * 0.21f / zf;
    const float fcx = cx_ + fx_ * hc[0] / zf, fcy = cy_ + fy_ * (hc[1] + 0.045f) / zf;
    const cv::Rect face(static_cast<int>(std::lround(fcx - fw / 2)), static_cast<int>(std::lround(fcy - fh / 2)),
                        static_cast<int>(std::lround(fw)), static_cast<int>(std::lround(fh)));
    pt.face_rect = face & cv::Rect(0, 0, w_, h_);
    pt.yaw_deg = q.yaw_deg + tr.camera_pan_deg;  // in the camera's axes, as the rest of the truth
    pt.pitch_deg = q.pitch_deg;
    pt.smile = q.smile;
    pt.left_arm = q.left;
    pt.right_arm = q.right;
    pt.motion = q.motion;
    // Visible head+torso pixels over projected ones (other people ignored).
    const auto bit = static_cast<std::uint8_t>(1u << i);
    const cv::Rect r = body_rect_[si];
    const auto head_id = static_cast<std::uint16_t>(kEllBase + head_index_[si]);
    int projected = 0, visible = 0;
    for (int v = r.y; v < r.y + r.height; ++v) {
      const std::uint8_t* mask = maskbuf_.ptr<std::uint8_t>(v);
      const auto* id = idbuf_.ptr<std::uint16_t>(v);
      for (int u = r.x; u < r.x + r.width; ++u) {
        if (!(mask[u] & bit)) continue;
        ++projected;
        visible += (id[u] == head_id || id[u] == head_id + 1) ? 1 : 0;  // head, then torso
      }
    }
    pt.visible_fraction = projected > 0 ? static_cast<float>(visible) / static_cast<float>(projected) : 0.f;
  }
  for (int i = tr.count; i < hal::kMaxTruthPeople; ++i) tr.people[static_cast<std::size_t>(i)] = {};
}

}  // namespace rapport::drivers::synthetic
