// The probabilistic tracker of thesis Sec. 3.1; see condensation.hpp for the
// frame protocol and the cues' parameters.
#include "rapport/perception/tracking/condensation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "condensation_internal.hpp"
#include "rapport/perception/people/person_tests.hpp"

namespace rapport::perception {

namespace {

constexpr float kPi = 3.14159265f;

// One 64-bit state per (seed, label, id): each track's noise is its own, so
// stepping tracks in another order (the pipeline sorts by depth) does not
// change any track's particles.
std::uint64_t mix(std::uint64_t x) noexcept {  // splitmix64's finaliser
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x != 0 ? x : 1;  // xorshift's one forbidden state
}

}  // namespace

using namespace condensation_detail;

Status CondensationConfig::validate() const {
  auto pos = [](float v) { return std::isfinite(v) && v > 0.f; };
  auto nonneg = [](float v) { return std::isfinite(v) && v >= 0.f; };
  if (particles < 1 || particles > kMaxParticles)
    return Status::error("condensation: particles must be in 1.." + std::to_string(kMaxParticles));
  if (!pos(sigma_c) || !pos(sigma_z_m) || !pos(sigma_g))
    return Status::error("condensation: sigma_c, sigma_z_m, sigma_g must be > 0");
  if (!pos(frame_interval_s) || frame_interval_s > 1.f)
    return Status::error("condensation: frame_interval_s in (0, 1]");
  if (!nonneg(sigma_pos_xy_m) || !nonneg(sigma_pos_z_m) || !nonneg(sigma_vel_mps) || !nonneg(init_sigma_pos_m) ||
      !nonneg(init_sigma_vel_mps))
    return Status::error("condensation: noise sigmas must be >= 0");
  if (!(velocity_decay >= 0.f && velocity_decay <= 1.f)) return Status::error("condensation: velocity_decay in [0, 1]");
  if (!pos(max_speed_mps) || !pos(depth_clip_m))
    return Status::error("condensation: max_speed_mps, depth_clip_m must be > 0");
  if (!(early_stop_head >= 0.f && early_stop_head < 1.f))
    return Status::error("condensation: early_stop_head in [0, 1)");
  if (border_samples < 8 || border_samples > kMaxBorderSamples)
    return Status::error("condensation: border_samples in 8.." + std::to_string(kMaxBorderSamples));
  if (!pos(gradient_floor)) return Status::error("condensation: gradient_floor must be > 0");
  if (!nonneg(reseed_gate_px) || !nonneg(reseed_gate_m) || !(reseed_fraction >= 0.f && reseed_fraction <= 1.f))
    return Status::error("condensation: reseed gates >= 0, reseed_fraction in [0, 1]");
  if (!(adapt_min_rho >= 0.f && adapt_min_rho <= 1.f)) return Status::error("condensation: adapt_min_rho in [0, 1]");
  if (max_samples_per_ellipse < 16) return Status::error("condensation: max_samples_per_ellipse >= 16");
  if (Status s = bins.validate(); !s) return s;
  return body.validate();
}

Status CondensationTracker::init(const CondensationConfig& config, const hal::StereoCalibration& calib) {
  ready_ = false;
  if (Status s = config.validate(); !s) return s;
  if (Status s = calib.validate(); !s) return s;
  config_ = config;
  calib_ = calib;
  grad_.create(calib.image_size, CV_16SC2);
  grad_.setTo(cv::Scalar::all(0));
  grad_source_ = nullptr;
  for (int k = 0; k < config.border_samples; ++k) {
    const float t = 2.f * kPi * static_cast<float>(k) / static_cast<float>(config.border_samples);
    cos_[static_cast<std::size_t>(k)] = std::cos(t);
    sin_[static_cast<std::size_t>(k)] = std::sin(t);
  }
  for (Slot& s : slots_) s.valid = false;
  head_obs_.reset(config.bins.size());
  torso_obs_.reset(config.bins.size());
  ready_ = true;
  return Status::ok();
}

bool CondensationTracker::inputs_ok(const FrameInputs& in) const noexcept {
  const cv::Size sz = calib_.image_size;
  if (!in.bins || !in.depth) return false;
  if (in.bins->type() != CV_8UC1 || in.bins->size() != sz) return false;
  if (in.depth->type() != CV_32FC1 || in.depth->size() != sz) return false;
  if (config_.use_foreground && (!in.foreground || in.foreground->type() != CV_8UC1 || in.foreground->size() != sz))
    return false;
  if (in.occlusion) {
    const cv::Mat& l = in.occlusion->labels();
    if (l.type() != CV_8UC1 || l.size() != sz) return false;
  }
  return true;
}

// 3x3 Sobel by hand: cv::Sobel's filter engine allocates its row buffers per
// call. Border pixels keep 0 (set at init), so they never look like edges.
void CondensationTracker::begin_frame(const FrameInputs& in) noexcept {
  grad_source_ = nullptr;
  if (!ready_ || !in.gray || in.gray->type() != CV_8UC1 || in.gray->size() != calib_.image_size) return;
  const cv::Mat& g = *in.gray;
  const int w = g.cols;
  for (int y = 1; y + 1 < g.rows; ++y) {
    const std::uint8_t* a = g.ptr<std::uint8_t>(y - 1);
    const std::uint8_t* b = g.ptr<std::uint8_t>(y);
    const std::uint8_t* c = g.ptr<std::uint8_t>(y + 1);
    std::int16_t* o = grad_.ptr<std::int16_t>(y);
    for (int x = 1; x + 1 < w; ++x) {
      const int gx = (a[x + 1] + 2 * b[x + 1] + c[x + 1]) - (a[x - 1] + 2 * b[x - 1] + c[x - 1]);
      const int gy = (c[x - 1] + 2 * c[x] + c[x + 1]) - (a[x - 1] + 2 * a[x] + a[x + 1]);
      o[2 * x] = static_cast<std::int16_t>(gx);
      o[2 * x + 1] = static_cast<std::int16_t>(gy);
    }
  }
  grad_source_ = g.data;
}

CondensationTracker::Slot* CondensationTracker::slot_for(const Track& track) noexcept {
  if (track.label < 1 || track.label > kMaxTracks) return nullptr;
  return &slots_[static_cast<std::size_t>(track.label - 1)];
}

// A fresh set around the track's state: position and velocity spread by the
// init sigmas (depth twice as much: stereo's coarsest axis).
void CondensationTracker::seed_slot(Slot& slot, const Track& track, float spread) noexcept {
  if (!slot.valid || slot.id != track.id) {
    slot.misses = 0;
    slot.rng = Rng{};
    slot.rng.s = mix(config_.seed ^ (static_cast<std::uint64_t>(track.label) << 56) ^
                     static_cast<std::uint64_t>(static_cast<std::uint32_t>(track.id)));
  }
  slot.id = track.id;
  slot.valid = true;
  const float sp = spread * config_.init_sigma_pos_m, sv = config_.init_sigma_vel_mps;
  for (int i = 0; i < config_.particles; ++i) {
    const auto k = static_cast<std::size_t>(i);
    Rng& r = slot.rng;
    slot.pos[k] = track.position_m + cv::Point3f(sp * r.gaussian(), sp * r.gaussian(), 2.f * sp * r.gaussian());
    slot.vel[k] = track.velocity_mps + cv::Point3f(sv * r.gaussian(), sv * r.gaussian(), sv * r.gaussian());
  }
}

std::span<const cv::Point3f> CondensationTracker::particles(std::uint8_t label) const noexcept {
  if (!ready_ || label < 1 || label > kMaxTracks) return {};
  const Slot& s = slots_[static_cast<std::size_t>(label - 1)];
  if (!s.valid) return {};
  return {s.pos.data(), static_cast<std::size_t>(config_.particles)};
}

// Eq. 3.1 with the calibration's principal point; y is down in rapport's camera frame.
void CondensationTracker::start(Track& track, const cv::Rect& face, float face_depth_m, const FrameInputs& in,
                                std::uint8_t drawn_as) noexcept {
  track.active = false;
  Slot* slot = slot_for(track);
  if (!ready_ || !slot || !inputs_ok(in) || !finite_positive(face_depth_m) || face.area() <= 0) return;
  track.head_px = head_from_face(face, face_depth_m, config_.body, calib_);
  track.depth_m = face_depth_m;
  track.position_m = back_project(track.head_px, head_centre_depth(face_depth_m, config_.body), calib_);
  track.velocity_mps = {0.f, 0.f, 0.f};
  track.face_rect = face_from_head(track.head_px, face_depth_m, config_.body, calib_);
  track.head_model.reset(config_.bins.size());
  track.torso_model.reset(config_.bins.size());
  const PersonProjection p = project_person(track.head_px, track.position_m.z, config_.body, calib_);
  const cv::Mat* labels = in.occlusion ? &in.occlusion->labels() : nullptr;
  const cv::Mat* fg = config_.use_foreground ? in.foreground : nullptr;
  AccumulateOptions opt;
  opt.stride = stride_for(p.head);
  const std::uint8_t own = drawn_as != 0 ? drawn_as : track.label;
  accumulate(track.head_model, *in.bins, p.head, labels, own, fg, opt);
  opt.stride = stride_for(p.torso);
  accumulate(track.torso_model, *in.bins, p.torso, labels, own, fg, opt);
  track.head_model.normalise();
  track.torso_model.normalise();
  track.confidence = 1.f;
  track.age_frames = 0;
  track.lost_frames = 0;
  track.active = !track.head_model.empty() || !track.torso_model.empty();
  if (track.active) {
    slot->valid = false;  // a restart is a new sequence of noise too
    seed_slot(*slot, track, 1.f);
  }
}

// Eq. 3.12 at the estimate (its histograms are in head_obs_/torso_obs_). A
// mostly hidden ellipse is skipped: its few pixels would be the occluder's
// border.
void CondensationTracker::update_models(Track& track, const CondensationObservation& at) noexcept {
  if (at.early_stopped) return;
  const EllipseStats* st[2] = {&est_head_, &est_torso_};
  ColourHistogram* obs[2] = {&head_obs_, &torso_obs_};
  ColourHistogram* model[2] = {&track.head_model, &track.torso_model};
  for (int k = 0; k < 2; ++k) {
    const EllipseStats& s = *st[k];
    if (obs[k]->empty() || 2 * s.pixels < s.total || s.rho < config_.adapt_min_rho) continue;
    model[k]->adapt(*obs[k]);
  }
}

StepResult CondensationTracker::step(Track& track, const FrameInputs& in, std::span<const cv::Rect> detected_faces,
                                     int max_particles) noexcept {
  StepResult r;
  Slot* slot = slot_for(track);
  if (!ready_ || !slot || !track.active || !inputs_ok(in) || !(track.depth_m > 0.f)) return r;
  r.valid = true;
  gradients_ = in.gray && in.gray->data == grad_source_ && grad_source_ != nullptr;
  if (!slot->valid || slot->id != track.id) {
    if (!(track.position_m.z > 0.f))
      track.position_m = back_project(track.head_px, head_centre_depth(track.depth_m, config_.body), calib_);
    seed_slot(*slot, track, 1.f);
  }
  const int n = config_.particles;
  const int budget = std::clamp(max_particles, 1, n);
  Rng& rng = slot->rng;
  const float dt = config_.frame_interval_s;

  // (1) Predict (Eq. 3.3) the particles to weigh: every (n / budget)-th.
  cv::Point3f mean_p{}, mean_v{};
  for (int j = 0; j < budget; ++j) {
    const auto i = static_cast<std::size_t>((2 * j + 1) * n / (2 * budget));
    const auto k = static_cast<std::size_t>(j);
    cv::Point3f v = config_.velocity_decay * slot->vel[i] +
                    config_.sigma_vel_mps * cv::Point3f(rng.gaussian(), rng.gaussian(), rng.gaussian());
    const float speed = std::sqrt(v.dot(v));
    if (speed > config_.max_speed_mps) v *= config_.max_speed_mps / speed;
    eval_vel_[k] = v;
    eval_pos_[k] = slot->pos[i] + dt * slot->vel[i] +
                   cv::Point3f(config_.sigma_pos_xy_m * rng.gaussian(), config_.sigma_pos_xy_m * rng.gaussian(),
                               config_.sigma_pos_z_m * rng.gaussian());
    mean_p += eval_pos_[k];
    mean_v += eval_vel_[k];
  }
  mean_p *= 1.f / static_cast<float>(budget);
  mean_v *= 1.f / static_cast<float>(budget);

  // (2) Re-seed: the detection nearest the prediction, if within both gates,
  // replaces an evenly spread reseed_fraction of the particles with samples
  // around its 3D head carrying the predicted velocity. They are then weighed
  // like the others (a mixture proposal without importance correction, as in
  // ICondensation's practice), so a detection pulls the set only as far as
  // the cues agree, and a wrong one dies at resampling.
  int face_used = -1;
  cv::Point2f face_head{};
  if (mean_p.z > 0.f && config_.reseed_fraction > 0.f) {
    const cv::Point2f pred_px = project(mean_p);
    const float pred_z = face_depth_of(mean_p);
    float best = config_.reseed_gate_px;
    cv::Point3f seed_m{};
    for (std::size_t f = 0; f < detected_faces.size() && f < 32; ++f) {
      const cv::Rect& face = detected_faces[f];
      if (face.area() <= 0) continue;
      const float fz = face_depth(face & cv::Rect(0, 0, in.depth->cols, in.depth->rows), *in.depth);
      const float z = finite_positive(fz) ? fz : pred_z;
      if (std::fabs(z - pred_z) > config_.reseed_gate_m) continue;
      const cv::Point2f h = head_from_face(face, z, config_.body, calib_);
      const auto dist = static_cast<float>(cv::norm(h - pred_px));
      if (dist <= best) {
        best = dist;
        face_used = static_cast<int>(f);
        face_head = h;
        seed_m = back_project(h, head_centre_depth(z, config_.body), calib_);
      }
    }
    const int m = static_cast<int>(std::lround(config_.reseed_fraction * static_cast<float>(budget)));
    if (face_used >= 0 && m > 0) {
      const float sp = config_.init_sigma_pos_m;
      for (int j = 0; j < budget; ++j) {
        if ((j + 1) * m / budget == j * m / budget) continue;  // m of budget, evenly spread
        const auto k = static_cast<std::size_t>(j);
        eval_pos_[k] = seed_m + cv::Point3f(sp * rng.gaussian(), sp * rng.gaussian(), 2.f * sp * rng.gaussian());
        eval_vel_[k] = mean_v + config_.sigma_vel_mps * cv::Point3f(rng.gaussian(), rng.gaussian(), rng.gaussian());
      }
    }
  }

  // (3) Measure, then lambda over all of them (Eq. 3.6), then the weights.
  double pix_h = 0, st_h = 0, pix_t = 0, st_t = 0;
  for (int j = 0; j < budget; ++j) {
    const auto k = static_cast<std::size_t>(j);
    obs_[k] = measure_hypothesis(track, in, eval_pos_[k], true);
    pix_h += obs_[k].head_pixels;
    st_h += obs_[k].head_stereo;
    pix_t += obs_[k].torso_pixels;
    st_t += obs_[k].torso_stereo;
  }
  lambda_h_ = pix_h > 0 ? static_cast<float>(st_h / pix_h) : 0.f;
  lambda_t_ = pix_t > 0 ? static_cast<float>(st_t / pix_t) : 0.f;
  float max_log = -INFINITY;
  double plain = 0;
  for (int j = 0; j < budget; ++j) {
    const auto k = static_cast<std::size_t>(j);
    finish(obs_[k], lambda_h_, lambda_t_);
    max_log = std::max(max_log, obs_[k].log_weight);
    plain += static_cast<double>(obs_[k].weight);
  }
  r.evaluated = budget;
  r.best_weight = std::exp(max_log);
  r.mean_weight = static_cast<float>(plain / budget);
  ++track.age_frames;
  if (!(max_log > -INFINITY)) {
    // Every particle stopped early: nobody with the track's colours near the
    // set. Keep the track; re-seed around it, wider each lost frame, so the
    // set neither drifts off on its velocities nor collapses on the spot.
    r.lost = true;
    ++slot->misses;
    track.confidence = 0.f;
    seed_slot(*slot, track, static_cast<float>(std::min(1 + slot->misses, 4)));
    return r;
  }
  // Weights relative to the best (its is 1), so the sums cannot underflow.
  double sw = 0;
  cv::Point3d sp{}, sv{};
  for (int j = 0; j < budget; ++j) {
    const auto k = static_cast<std::size_t>(j);
    const double w = obs_[k].log_weight > -INFINITY ? std::exp(static_cast<double>(obs_[k].log_weight - max_log)) : 0.0;
    rel_[k] = w;
    sw += w;
    sp += w * cv::Point3d(eval_pos_[k]);
    sv += w * cv::Point3d(eval_vel_[k]);
  }

  // (4) The mean state E[S(t)].
  const cv::Point3f est(static_cast<float>(sp.x / sw), static_cast<float>(sp.y / sw), static_cast<float>(sp.z / sw));
  const cv::Point3f vel(static_cast<float>(sv.x / sw), static_cast<float>(sv.y / sw), static_cast<float>(sv.z / sw));

  // (5) Systematic resampling of the full set from the weighed particles;
  // it keeps their order, which the even spread of (1) relies on.
  {
    const double step_w = sw / n;
    double target = static_cast<double>(rng.uniform()) * step_w, cum = rel_[0];
    std::size_t k = 0;
    for (int i = 0; i < n; ++i) {
      while (cum < target && k + 1 < static_cast<std::size_t>(budget)) cum += rel_[++k];
      slot->pos[static_cast<std::size_t>(i)] = eval_pos_[k];
      slot->vel[static_cast<std::size_t>(i)] = eval_vel_[k];
      target += step_w;
    }
  }

  // (6) The track, and the models from the estimate's own observation (not
  // counted in the budget, as the FLPF's model update is not).
  const CondensationObservation at = measure_hypothesis(track, in, est, false);
  if (at.face_depth_m > kMinFaceDepthM) {
    CondensationObservation a = at;
    finish(a, lambda_h_, lambda_t_);
    track.confidence = std::clamp(a.weight, 0.f, 1.f);
    track.position_m = est;
    track.velocity_mps = vel;
    track.head_px = at.head_px;
    track.depth_m = at.face_depth_m;
    // The face from the estimate and its depth (as the FLPF reports it).
    track.face_rect = face_from_head(track.head_px, track.depth_m, config_.body, calib_);
    update_models(track, at);
  }
  slot->misses = 0;
  return r;
}

}  // namespace rapport::perception
