// The probabilistic tracker's cues (thesis Sec. 3.1, Eq. 3.4-3.10): colour
// and depth over the head and torso ellipses, and the head ellipse's fit to
// the image gradient. See condensation.hpp.
#include <algorithm>
#include <cmath>

#include "condensation_internal.hpp"
#include "rapport/perception/people/person_tests.hpp"
#include "rapport/perception/tracking/condensation.hpp"

namespace rapport::perception {

using namespace condensation_detail;

cv::Point2f CondensationTracker::project(cv::Point3f h) const noexcept {
  return {static_cast<float>(calib_.cx) + static_cast<float>(calib_.fx) * h.x / h.z,
          static_cast<float>(calib_.cy) + static_cast<float>(calib_.fy) * h.y / h.z};
}

int CondensationTracker::stride_for(const Ellipse& e) const noexcept {
  const double area = 3.14159265 * static_cast<double>(e.half_axes.width) * static_cast<double>(e.half_axes.height);
  const int s = static_cast<int>(std::ceil(std::sqrt(area / config_.max_samples_per_ellipse)));
  return std::clamp(s, 1, 16);
}

// One pass over an ellipse: its colour histogram (into obs) against `model`,
// and Eq. 3.5's kernel-weighted mean depth over the pixels with stereo, both
// from the pixels nobody nearer claimed. Each depth is first clamped to
// depth_clip_m of the hypothesis' surface: unclamped, the wall metres behind
// a head 5 px off its ellipse moves the mean by ~0.3 m, the particles then
// recede to match and slide off the person; clamped, a ellipse wholly on
// the background still reads depth_clip_m off (-4.5 in logs at 0.3 m).
CondensationTracker::EllipseStats CondensationTracker::measure(const Ellipse& e, const ColourHistogram& model,
                                                               ColourHistogram& obs, const FrameInputs& in,
                                                               std::uint8_t self, float surface_m) const noexcept {
  EllipseStats st;
  const float z_lo = surface_m - config_.depth_clip_m, z_hi = surface_m + config_.depth_clip_m;
  obs.clear();
  obs.count = config_.bins.size();
  const cv::Mat* labels = in.occlusion ? &in.occlusion->labels() : nullptr;
  const cv::Mat* fg = config_.use_foreground ? in.foreground : nullptr;
  const int step = stride_for(e);
  const float ia = 1.f / e.half_axes.width, ib = 1.f / e.half_axes.height;
  double sw = 0, swz = 0;
  int total = 0, pixels = 0, stereo = 0;
  for (Span s : EllipseSpans(e, in.bins->size(), step)) {
    const std::uint8_t* b = in.bins->ptr<std::uint8_t>(s.y);
    const float* d = in.depth->ptr<float>(s.y);
    const std::uint8_t* l = labels ? labels->ptr<std::uint8_t>(s.y) : nullptr;
    const std::uint8_t* f = fg ? fg->ptr<std::uint8_t>(s.y) : nullptr;
    const float dy = (static_cast<float>(s.y) - e.centre.y) * ib, dy2 = dy * dy;
    float hist_add = 0.f;
    for (int x = (s.x0 + step - 1) / step * step; x < s.x1; x += step) {
      ++total;
      if (l && !is_free(l[x], self)) continue;
      ++pixels;
      if (!f || f[x]) {
        obs.bin[b[x]] += 1.f;
        hist_add += 1.f;
      }
      if (finite_positive(d[x])) {
        ++stereo;
        const float dx = (static_cast<float>(x) - e.centre.x) * ia;
        // w(r) = 1 - r^2 (Eq. 3.5), so the border, where an occluder or the
        // background shows first, counts least.
        const double w = static_cast<double>(std::max(0.f, 1.f - dx * dx - dy2));
        sw += w;
        swz += w * static_cast<double>(std::clamp(d[x], z_lo, z_hi));
      }
    }
    obs.total += hist_add;
  }
  const int area = step * step;
  st.total = total * area;
  st.pixels = pixels * area;
  st.stereo = stereo * area;
  st.rho = obs.bhattacharyya(model);
  if (sw > 0) st.mu_z = static_cast<float>(swz / sw);
  return st;
}

// Eq. 3.8: 1 - the mean |n . g| over border points, n the ellipse's unit
// normal and g the Sobel gradient over max(|g|, gradient_floor), so a strong
// edge counts by direction alone and a weak one by direction and strength.
// Points outside the image or on someone nearer do not count; when fewer
// than half the points remain, the mean is still over half of them, so a
// border that left the image cannot look like a perfect fit.
float CondensationTracker::fitting(const Ellipse& e, const FrameInputs& in, std::uint8_t self) const noexcept {
  const cv::Mat* labels = in.occlusion ? &in.occlusion->labels() : nullptr;
  const float a = e.half_axes.width, b = e.half_axes.height;
  if (!(a > 0.f) || !(b > 0.f)) return 1.f;
  const int w = grad_.cols, h = grad_.rows;
  const float floor = config_.gradient_floor;
  float sum = 0.f;
  int used = 0;
  for (int k = 0; k < config_.border_samples; ++k) {
    const float c = cos_[static_cast<std::size_t>(k)], s = sin_[static_cast<std::size_t>(k)];
    const int x = static_cast<int>(std::lround(e.centre.x + a * c));
    const int y = static_cast<int>(std::lround(e.centre.y + b * s));
    if (x < 1 || y < 1 || x >= w - 1 || y >= h - 1) continue;
    if (labels && !is_free(labels->ptr<std::uint8_t>(y)[x], self)) continue;
    // The normal of x^2/a^2 + y^2/b^2 = 1 at (a cos t, b sin t) is (cos t / a, sin t / b).
    float nx = c / a, ny = s / b;
    const float nn = 1.f / std::sqrt(nx * nx + ny * ny);
    nx *= nn;
    ny *= nn;
    const std::int16_t* g = grad_.ptr<std::int16_t>(y) + 2 * x;
    const float gx = g[0], gy = g[1];
    const float mag = std::sqrt(gx * gx + gy * gy);
    sum += std::fabs(nx * gx + ny * gy) / std::max(mag, floor);
    ++used;
  }
  const int n = std::max(used, (config_.border_samples + 1) / 2);
  return 1.f - sum / static_cast<float>(n);
}

CondensationObservation CondensationTracker::measure_hypothesis(const Track& track, const FrameInputs& in,
                                                                cv::Point3f head_m, bool allow_early_stop) noexcept {
  CondensationObservation o;
  o.face_depth_m = face_depth_of(head_m);
  // Eq. 3.5's mean over a head-like ellipsoid's front, (1 - r^2)-weighted:
  // E[sqrt(1 - r^2)] = 0.8 of the half depth in front of the centre.
  o.surface_depth_m = head_m.z - 0.4f * config_.body.head_depth_m;
  if (!(o.face_depth_m > kMinFaceDepthM) || !std::isfinite(head_m.x) || !std::isfinite(head_m.y)) {
    o.early_stopped = true;
    est_head_ = est_torso_ = EllipseStats{};
    return o;
  }
  o.head_px = project(head_m);
  // Ellipses sized at the head centre's depth (Eq. 3.2), the size of the
  // silhouette: sized at the face (as the FLPF and the occlusion map do) they
  // are 10% wider at 1.2 m, and the ring of wall metres behind biases Eq.
  // 3.5's mean by ~0.1 m even under its kernel.
  const PersonProjection p = project_person(o.head_px, head_m.z, config_.body, calib_);
  const std::uint8_t self = track.label;
  est_head_ = measure(p.head, track.head_model, head_obs_, in, self, o.surface_depth_m);
  o.head_rho = est_head_.rho;
  o.head_mu_z_m = est_head_.mu_z;
  o.head_pixels = est_head_.pixels;
  o.head_stereo = est_head_.stereo;
  if (allow_early_stop && colour_term(o.head_rho, config_.sigma_c) < config_.early_stop_head) {
    o.early_stopped = true;
    est_torso_ = EllipseStats{};
    return o;
  }
  est_torso_ = measure(p.torso, track.torso_model, torso_obs_, in, self, o.surface_depth_m);
  o.torso_rho = est_torso_.rho;
  o.torso_mu_z_m = est_torso_.mu_z;
  o.torso_pixels = est_torso_.pixels;
  o.torso_stereo = est_torso_.stereo;
  o.fitting = gradients_ ? fitting(p.head, in, self) : 0.f;
  return o;
}

// Eq. 3.7, 3.9, 3.10 without their constants, which are common to every
// particle of the frame (sigma_z(t) = sigma_z / lambda is per frame). In
// logs: at sigma_z = 0.1 m the product underflows a float 0.5 m off, and a set
// that slid that far must still see which of its particles is least wrong.
void CondensationTracker::finish(CondensationObservation& o, float lambda_h, float lambda_t) const noexcept {
  auto log_depth = [&](float mu, float lambda) {
    // lambda = 0: mu_z is uniform (Sec. 3.1), the factor constant.
    if (!(lambda > 0.f)) return 0.f;
    // No stereo under this particle while others have some: neither evidence
    // for nor against it, so the value one sigma out.
    if (!std::isfinite(mu)) return -0.5f;
    const float dz = (mu - o.surface_depth_m) * lambda / config_.sigma_z_m;
    return -0.5f * dz * dz;
  };
  const float ic2 = 1.f / (config_.sigma_c * config_.sigma_c);
  const float lh = -0.5f * (1.f - std::clamp(o.head_rho, 0.f, 1.f)) * ic2 + log_depth(o.head_mu_z_m, lambda_h);
  o.head_term = std::exp(lh);
  if (o.early_stopped) {
    o.torso_term = o.gradient_term = o.weight = 0.f;
    o.log_weight = -INFINITY;
    return;
  }
  const float lt = -0.5f * (1.f - std::clamp(o.torso_rho, 0.f, 1.f)) * ic2 + log_depth(o.torso_mu_z_m, lambda_t);
  const float lg = -0.5f * o.fitting * o.fitting / (config_.sigma_g * config_.sigma_g);
  o.torso_term = std::exp(lt);
  o.gradient_term = std::exp(lg);
  o.log_weight = lh + lt + lg;
  o.weight = std::exp(o.log_weight);
}

CondensationObservation CondensationTracker::observe(const Track& track, const FrameInputs& in, cv::Point3f head_m,
                                                     float lambda_h, float lambda_t) noexcept {
  if (!ready_ || !inputs_ok(in)) return {};
  gradients_ = in.gray && in.gray->data == grad_source_ && grad_source_ != nullptr;
  CondensationObservation o = measure_hypothesis(track, in, head_m, false);
  finish(o, lambda_h, lambda_t);
  return o;
}

}  // namespace rapport::perception
