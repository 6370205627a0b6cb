// Colour particle filter after K. Nummiaro, E. Koller-Meier, L. Van Gool, "An
// adaptive color-based particle filter", Image and Vision Computing 21 (2003):
// per frame select (resample by weight), propagate (constant velocity plus
// noise), observe (Epanechnikov-weighted colour histogram of each particle's
// head ellipse against the model, Bhattacharyya rho), estimate (weighted mean
// state), and adapt the model when the estimate matches it well.
//
// Our adaptation, as the thesis': the region is the head ellipse the FLPF
// uses, built from the detected face; the colour model is ours (HSV bins,
// ColourHistogram); no depth, foreground or occlusion. Nothing allocates after
// construction: the particles live in fixed arrays.
//
// The state is the head centre itself, and the face rectangle scales with it
// about the start's face-to-head offset, so head_px is the rule every
// baseline follows (rectangle centre + offset scaled by the width ratio)
// without the rectangle's rounding.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "baselines_internal.hpp"
#include "rapport/perception/tracking/particle_rng.hpp"

namespace rapport::perception::baselines {

namespace {

struct Particle {
  float x = 0.f, y = 0.f;    // head-ellipse centre, pixels
  float vx = 0.f, vy = 0.f;  // pixels per frame
  float s = 1.f;             // size relative to the start's head ellipse
};

class NummiaroTracker final : public BaselineTracker {
 public:
  explicit NummiaroTracker(const NummiaroConfig& config)
      : config_(config), n_(static_cast<std::size_t>(config.particles)) {
    inv_two_sigma2_ = 1.f / (2.f * config_.sigma * config_.sigma);
    model_.reset(config_.bins.size());
    observed_.reset(config_.bins.size());
  }

  const char* name() const noexcept override { return "nummiaro"; }

  Status start(const BaselineInputs& in, const cv::Rect& face, cv::Point2f head_px) override {
    started_ = false;
    last_ = {};
    if (!image_ok(in.bins, CV_8UC1)) return Status::error("nummiaro: needs the CV_8UC1 bin image");
    if ((face & cv::Rect({0, 0}, in.bins->size())).area() <= 0 || !std::isfinite(head_px.x) ||
        !std::isfinite(head_px.y))
      return Status::error("nummiaro: face rectangle outside the image or non-finite head centre");
    size_ = in.bins->size();
    base_half_ = {config_.head_half_width_per_face * static_cast<float>(face.width),
                  config_.head_half_height_per_face * static_cast<float>(face.height)};
    face_size_ = {static_cast<float>(face.width), static_cast<float>(face.height)};
    face_offset_ = HeadAnchor::centre(face) - head_px;
    model_.reset(config_.bins.size());
    accumulate(model_, *in.bins, ellipse(Particle{head_px.x, head_px.y, 0.f, 0.f, 1.f}), nullptr, 0, nullptr,
               options(1.f));
    if (model_.empty()) return Status::error("nummiaro: the head ellipse has no pixels in the image");
    model_.normalise();
    rng_.seed(config_.seed);
    const Particle p0{head_px.x, head_px.y, 0.f, 0.f, 1.f};
    for (std::size_t i = 0; i < n_; ++i) {
      particles_[i] = p0;
      weights_[i] = 1.f / static_cast<float>(n_);
    }
    last_ = {true, face, head_px};
    started_ = true;
    return Status::ok();
  }

  BaselineEstimate update(const BaselineInputs& in) override {
    if (!started_ || !image_ok(in.bins, CV_8UC1, size_)) return {false, last_.face_rect, last_.head_px};
    resample();
    float total = 0.f, best_rho = 0.f;
    for (std::size_t i = 0; i < n_; ++i) {
      propagate(particles_[i]);
      const float rho = observe(*in.bins, particles_[i]);
      best_rho = std::max(best_rho, rho);
      weights_[i] = std::exp(-(1.f - rho) * inv_two_sigma2_);
      total += weights_[i];
    }
    if (!(total > 0.f) || !std::isfinite(total) || !(best_rho > 0.f)) {
      // Nothing resembles the model: keep the cloud spread evenly and the
      // last estimate, so the next frame searches from there.
      for (std::size_t i = 0; i < n_; ++i) weights_[i] = 1.f / static_cast<float>(n_);
      return {false, last_.face_rect, last_.head_px};
    }
    Particle mean{0.f, 0.f, 0.f, 0.f, 0.f};
    for (std::size_t i = 0; i < n_; ++i) {
      weights_[i] /= total;
      const Particle& p = particles_[i];
      const float w = weights_[i];
      mean.x += w * p.x;
      mean.y += w * p.y;
      mean.vx += w * p.vx;
      mean.vy += w * p.vy;
      mean.s += w * p.s;
    }
    if (config_.adapt_alpha > 0.f && observe(*in.bins, mean) >= config_.adapt_min_rho)
      model_.blend(observed_, config_.adapt_alpha);
    last_ = {true, face_rect(mean), {mean.x, mean.y}};
    return last_;
  }

 private:
  Ellipse ellipse(const Particle& p) const noexcept {
    return {{p.x, p.y}, {p.s * base_half_.width, p.s * base_half_.height}};
  }
  AccumulateOptions options(float s) const noexcept {
    const float area = 3.14159265f * s * s * base_half_.width * base_half_.height;
    AccumulateOptions o;
    o.stride =
        std::max(1, static_cast<int>(std::ceil(std::sqrt(area / static_cast<float>(config_.max_samples_per_ellipse)))));
    o.kernel = true;
    return o;
  }
  float observe(const cv::Mat& bins, const Particle& p) noexcept {
    observed_.reset(config_.bins.size());
    if (accumulate(observed_, bins, ellipse(p), nullptr, 0, nullptr, options(p.s)) <= 0) return 0.f;
    return model_.bhattacharyya(observed_);
  }
  // Systematic resampling: one uniform draw, N evenly spaced pointers into
  // the cumulative weights; O(N) and low variance.
  void resample() noexcept {
    const float step = 1.f / static_cast<float>(n_);
    float u = rng_.uniform() * step, cumulative = weights_[0];
    std::size_t j = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      while (u > cumulative && j + 1 < n_) cumulative += weights_[++j];
      selected_[i] = particles_[j];
      u += step;
    }
    std::copy_n(selected_.begin(), n_, particles_.begin());
  }
  void propagate(Particle& p) noexcept {
    const float hw = p.s * base_half_.width, hh = p.s * base_half_.height;
    p.vx += config_.velocity_noise * hw * rng_.gaussian();
    p.vy += config_.velocity_noise * hh * rng_.gaussian();
    p.x += p.vx + config_.position_noise * hw * rng_.gaussian();
    p.y += p.vy + config_.position_noise * hh * rng_.gaussian();
    p.s = std::clamp(p.s * std::exp(config_.scale_noise * rng_.gaussian()), config_.min_scale, config_.max_scale);
    // A particle pushed off the image stops there rather than carrying its
    // velocity further out.
    const float xmax = static_cast<float>(size_.width - 1), ymax = static_cast<float>(size_.height - 1);
    if (p.x < 0.f || p.x > xmax) {
      p.x = std::clamp(p.x, 0.f, xmax);
      p.vx = 0.f;
    }
    if (p.y < 0.f || p.y > ymax) {
      p.y = std::clamp(p.y, 0.f, ymax);
      p.vy = 0.f;
    }
  }
  cv::Rect face_rect(const Particle& p) const noexcept {
    const float w = p.s * face_size_.width, h = p.s * face_size_.height;
    const float cx = p.x + p.s * face_offset_.x, cy = p.y + p.s * face_offset_.y;
    return {static_cast<int>(std::lround(cx - 0.5f * w)), static_cast<int>(std::lround(cy - 0.5f * h)),
            static_cast<int>(std::lround(w)), static_cast<int>(std::lround(h))};
  }

  NummiaroConfig config_;
  std::size_t n_;
  float inv_two_sigma2_ = 1.f;
  ParticleRng rng_;
  std::array<Particle, NummiaroConfig::kMaxParticles> particles_{}, selected_{};
  std::array<float, NummiaroConfig::kMaxParticles> weights_{};
  ColourHistogram model_, observed_;
  cv::Size size_{};
  cv::Size2f base_half_{}, face_size_{};
  cv::Point2f face_offset_{};  // face centre - head centre at start, at scale 1
  BaselineEstimate last_{};
  bool started_ = false;
};

}  // namespace

std::unique_ptr<BaselineTracker> make_nummiaro(const NummiaroConfig& config) {
  return std::make_unique<NummiaroTracker>(config);
}

}  // namespace rapport::perception::baselines
