#include "rapport/perception/background/background.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "morphology.hpp"

namespace rapport::perception {

namespace {

// Gain histogram: intensity ratios in [kRatioLo, kRatioHi), linear bins of
// 0.0022; a linear scale avoids a log per sample and is fine enough, since
// the median is interpolated inside its bin.
constexpr int kGainBins = 1024;
constexpr float kRatioLo = 0.25f, kRatioHi = 2.5f;
constexpr int kGainStride = 4;       // every 4th pixel of every 4th row: 1/16
constexpr int kMinGainSamples = 64;  // fewer: keep the previous gain

bool finite_positive(float v) noexcept { return v > 0.f && std::isfinite(v); }

}  // namespace

Status BackgroundConfig::validate() const {
  if (learn_frames < 1 || learn_frames > 100000) return Status::error("learn_frames must be in 1..100000");
  if (!finite_positive(luma_sigmas) || !finite_positive(chroma_sigmas) || !finite_positive(depth_sigmas))
    return Status::error("luma_sigmas, chroma_sigmas and depth_sigmas must be positive");
  if (!(luma_floor >= 0.f && luma_floor < 255.f)) return Status::error("luma_floor must be in [0, 255)");
  if (!(luma_relative >= 0.f && luma_relative < 1.f)) return Status::error("luma_relative must be in [0, 1)");
  if (!(chroma_floor >= 0.f && chroma_floor < 1.f)) return Status::error("chroma_floor must be in [0, 1)");
  if (!(dark_intensity >= 0.f && dark_intensity < 255.f)) return Status::error("dark_intensity must be in [0, 255)");
  if (!(depth_match_colour_factor >= 1.f && std::isfinite(depth_match_colour_factor)))
    return Status::error("depth_match_colour_factor must be >= 1");
  if (!(depth_sigma_per_m2 >= 0.f && std::isfinite(depth_sigma_per_m2)))
    return Status::error("depth_sigma_per_m2 must be >= 0");
  if (!(depth_floor_m >= 0.f && std::isfinite(depth_floor_m))) return Status::error("depth_floor_m must be >= 0");
  if (!(min_depth_validity > 0.f && min_depth_validity <= 1.f))
    return Status::error("min_depth_validity must be in (0, 1]");
  if (!(unknown_background_near_m >= 0.f && std::isfinite(unknown_background_near_m)))
    return Status::error("unknown_background_near_m must be >= 0");
  if (!(adapt_rate >= 0.f && adapt_rate < 1.f)) return Status::error("adapt_rate must be in [0, 1)");
  if (heal_frames < 0 || heal_frames > 100000) return Status::error("heal_frames must be in 0..100000");
  if (colour_frames < 0 || colour_frames > 1000) return Status::error("colour_frames must be in 0..1000");
  if (forget_hold_frames < 0 || forget_hold_frames > 100000)
    return Status::error("forget_hold_frames must be in 0..100000");
  return Status::ok();
}

Status BackgroundModel::init(const BackgroundConfig& config, cv::Size size) {
  if (auto s = config.validate(); !s) return s;
  if (size.width < 1 || size.height < 1) return Status::error("background: image size must be positive");
  config_ = config;
  size_ = size;
  // Rows padded to a multiple of 8 pixels, the classification's step.
  stride_ = (static_cast<std::size_t>(size.width) + 7) & ~std::size_t{7};
  const std::size_t n = stride_ * static_cast<std::size_t>(size.height);
  for (auto* plane : {&model_.s, &model_.var_s, &model_.r, &model_.g, &model_.var_c, &model_.z, &model_.var_z,
                      &model_.depth_valid, &model_.age, &model_.farther})
    plane->assign(n, 0.f);
  for (auto* plane : {&learning_.z, &learning_.ss, &learning_.n, &learning_.valid}) plane->assign(n, 0.f);
  for (auto* row : {&row_s_, &row_r_, &row_g_, &row_z_}) row->assign(stride_, 0.f);
  row_out_.assign(stride_, 0);
  inv_count_.resize(static_cast<std::size_t>(config.learn_frames) + 1);
  inv_count_[0] = 0.f;
  for (std::size_t k = 1; k < inv_count_.size(); ++k) inv_count_[k] = 1.f / static_cast<float>(k);
  mask_.create(size, CV_8UC1);
  raw_.create(size, CV_8UC1);
  work_.create(size, CV_8UC1);
  tmp_.create(size, CV_8UC1);
  gain_hist_.assign(kGainBins, 0);
  // A frozen model (rate 0) never matures into a rate of its own.
  mature_age_ = config.adapt_rate > 0.f ? 1.f / config.adapt_rate : 1e9f;
  initialised_ = true;
  reset();
  return Status::ok();
}

void BackgroundModel::reset() noexcept {
  learnt_ = 0;
  gain_ = 1.0;
  fraction_ = 0.0;
  healed_ = 0;
  for (auto* plane :
       {&model_.s, &model_.var_s, &model_.r, &model_.g, &model_.var_c, &model_.z, &model_.var_z, &model_.depth_valid,
        &model_.age, &model_.farther, &learning_.z, &learning_.ss, &learning_.n, &learning_.valid})
    std::fill(plane->begin(), plane->end(), 0.f);
  if (!mask_.empty()) {
    mask_.setTo(cv::Scalar::all(0));
    raw_.setTo(cv::Scalar::all(0));
  }
}

Status BackgroundModel::apply(const cv::Mat& bgr, const cv::Mat& depth) {
  if (!initialised_) return Status::error("background: apply before init");
  if (bgr.type() != CV_8UC3) return Status::error("background: image must be CV_8UC3");
  if (bgr.size() != size_) return Status::error("background: image size differs from init");
  if (!depth.empty()) {
    if (depth.type() != CV_32FC1) return Status::error("background: depth must be CV_32FC1");
    if (depth.size() != size_) return Status::error("background: depth size differs from init");
  }
  if (learnt_ < config_.learn_frames) {
    learn(bgr, depth);
    return Status::ok();
  }
  if (config_.track_gain) estimate_gain(bgr);
  classify(bgr, depth);
  if (config_.morphology) {
    // Open removes specks (stereo outliers, noise), close fills pinholes.
    detail::erode3x3(raw_, work_, tmp_);
    detail::dilate3x3(work_, mask_, tmp_);
    detail::dilate3x3(mask_, work_, tmp_);
    detail::erode3x3(work_, mask_, tmp_);
  } else {
    raw_.copyTo(mask_);
  }
  const int fg = cv::countNonZero(mask_);
  fraction_ = static_cast<double>(fg) / static_cast<double>(size_.area());
  return Status::ok();
}

// Welford's running mean and sum of squares, exact in float over a few dozen
// frames (no large sums to cancel).
void BackgroundModel::learn(const cv::Mat& bgr, const cv::Mat& depth) noexcept {
  const float inv_n = inv_count_[static_cast<std::size_t>(learnt_) + 1];
  const int w = size_.width;
  Planes& m = model_;
  for (int y = 0; y < size_.height; ++y) {
    row_features(bgr.ptr<std::uint8_t>(y));
    const float* zr = depth.empty() ? nullptr : depth.ptr<float>(y);
    const std::size_t o = static_cast<std::size_t>(y) * stride_;
    for (int x = 0; x < w; ++x) {
      const std::size_t i = o + static_cast<std::size_t>(x);
      const float s = row_s_[static_cast<std::size_t>(x)], r = row_r_[static_cast<std::size_t>(x)],
                  g = row_g_[static_cast<std::size_t>(x)];
      const float ds = s - m.s[i];
      m.s[i] += ds * inv_n;
      m.var_s[i] += ds * (s - m.s[i]);
      const float dr = r - m.r[i], dg = g - m.g[i];
      m.r[i] += dr * inv_n;
      m.g[i] += dg * inv_n;
      m.var_c[i] += dr * (r - m.r[i]) + dg * (g - m.g[i]);
      if (zr && zr[x] > 0.f && zr[x] < std::numeric_limits<float>::infinity()) learn_depth(i, zr[x]);
    }
  }
  if (++learnt_ == config_.learn_frames) finish_learning();
}

// Two depth modes per pixel while learning (Harville's mixture, cut to what
// a short learning phase needs): someone who walks through, or stands part
// of the time, makes a second mode rather than a mean between them and the
// wall. Mode A lives in the model's planes (z, var_z as a sum of squares,
// depth_valid as its count), mode B and the count of valid samples in
// learning_. A sample that fits neither replaces the weaker mode.
void BackgroundModel::learn_depth(std::size_t i, float z) noexcept {
  Planes& m = model_;
  ModeB& b = learning_;
  b.valid[i] += 1.f;
  const auto fits = [&](float mean) {
    const float tol = config_.depth_sigmas * std::max(config_.depth_sigma_per_m2 * mean * mean, config_.depth_floor_m);
    return std::fabs(z - mean) <= tol;
  };
  const auto welford = [&](float& mean, float& ss, float& n) {
    n += 1.f;
    const float d = z - mean;
    mean += d * inv_count_[static_cast<std::size_t>(n)];
    ss += d * (z - mean);
  };
  if (m.depth_valid[i] == 0.f || fits(m.z[i])) {
    welford(m.z[i], m.var_z[i], m.depth_valid[i]);
  } else if (b.n[i] == 0.f || fits(b.z[i])) {
    welford(b.z[i], b.ss[i], b.n[i]);
  } else if (m.depth_valid[i] <= b.n[i]) {
    m.z[i] = z, m.var_z[i] = 0.f, m.depth_valid[i] = 1.f;
  } else {
    b.z[i] = z, b.ss[i] = 0.f, b.n[i] = 1.f;
  }
}

// The background is the farthest mode seen often enough (a fifth of the
// frames, at least 3); a pixel whose mode held fewer than 4 in 5 of its
// valid samples saw something else too, so its colour statistics are mixed:
// it relearns them as a young pixel.
void BackgroundModel::finish_learning() noexcept {
  const float inv_n = inv_count_[static_cast<std::size_t>(learnt_)];
  const float min_n = std::max(3.f, 0.2f * static_cast<float>(learnt_));
  Planes& m = model_;
  ModeB& b = learning_;
  for (std::size_t i = 0; i < m.s.size(); ++i) {
    m.var_s[i] *= inv_n;
    m.var_c[i] *= inv_n;
    const float na = m.depth_valid[i], nb = b.n[i];
    const bool take_b = nb >= min_n ? (na < min_n || b.z[i] > m.z[i]) : (na < min_n && nb > na);
    if (take_b) {
      m.z[i] = b.z[i];
      m.var_z[i] = b.ss[i];
    }
    const float n = take_b ? nb : na;
    m.var_z[i] *= inv_count_[static_cast<std::size_t>(n)];
    m.depth_valid[i] = b.valid[i] * inv_n;
    m.age[i] = n < 0.8f * b.valid[i] ? 0.f : mature_age_;
  }
}

BackgroundModel::PixelDepth BackgroundModel::depth_at(int x, int y) const noexcept {
  if (!initialised_ || x < 0 || y < 0 || x >= size_.width || y >= size_.height) return {};
  const std::size_t i = static_cast<std::size_t>(y) * stride_ + static_cast<std::size_t>(x);
  return {model_.z[i], std::sqrt(std::max(model_.var_z[i], 0.f)), model_.depth_valid[i], model_.age[i]};
}

void BackgroundModel::forget(const cv::Mat& mask, cv::Rect roi, float far_z_m) noexcept {
  if (!initialised_ || mask.type() != CV_8UC1 || mask.size() != size_ || !(far_z_m > 0.f) || !std::isfinite(far_z_m))
    return;
  roi &= cv::Rect(0, 0, size_.width, size_.height);
  Planes& m = model_;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const std::uint8_t* row = mask.ptr<std::uint8_t>(y);
    const std::uint8_t* fg = mask_.ptr<std::uint8_t>(y);
    const std::size_t o = static_cast<std::size_t>(y) * stride_;
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      // Foreground already (someone else, in front or passing): the model is
      // right there and keeps its colour.
      if (!row[x] || fg[x]) continue;
      const std::size_t i = o + static_cast<std::size_t>(x);
      m.z[i] = far_z_m;
      m.var_z[i] = 0.f;
      m.depth_valid[i] = 1.f;
      m.age[i] = -static_cast<float>(config_.forget_hold_frames);
      m.farther[i] = 0.f;
    }
  }
}

void BackgroundModel::renew(const cv::Mat& mask, cv::Rect roi) noexcept {
  if (!initialised_ || mask.type() != CV_8UC1 || mask.size() != size_) return;
  roi &= cv::Rect(0, 0, size_.width, size_.height);
  const float hold = -static_cast<float>(config_.forget_hold_frames);
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const std::uint8_t* row = mask.ptr<std::uint8_t>(y);
    float* age = model_.age.data() + static_cast<std::size_t>(y) * stride_;
    for (int x = roi.x; x < roi.x + roi.width; ++x)
      if (row[x] && age[x] < 0.f) age[x] = hold;
  }
}

// The median of (current / learnt) intensity over pixels that were background
// last frame. A median, because people cover part of the image; background
// pixels only, so a large person does not drag it either.
void BackgroundModel::estimate_gain(const cv::Mat& bgr) noexcept {
  std::fill(gain_hist_.begin(), gain_hist_.end(), 0u);
  constexpr float kScale = kGainBins / (kRatioHi - kRatioLo);
  int n = 0;
  const int w = size_.width;
  for (int y = kGainStride / 2; y < size_.height; y += kGainStride) {
    const std::uint8_t* px = bgr.ptr<std::uint8_t>(y);
    const std::uint8_t* prev = mask_.ptr<std::uint8_t>(y);
    const float* row = model_.s.data() + static_cast<std::size_t>(y) * stride_;
    for (int x = kGainStride / 2; x < w; x += kGainStride) {
      if (prev[x]) continue;
      const std::uint8_t* p = px + 3 * x;
      // Clipped or nearly black pixels do not scale with the light.
      if (std::max({p[0], p[1], p[2]}) >= 250) continue;
      const float s = static_cast<float>(p[0] + p[1] + p[2]);
      const float ms = row[x];
      if (s < 24.f || ms < 48.f || ms > 705.f) continue;
      const float bin = (s / ms - kRatioLo) * kScale;
      if (!(bin >= 0.f && bin < static_cast<float>(kGainBins))) continue;
      ++gain_hist_[static_cast<std::size_t>(bin)];
      ++n;
    }
  }
  if (n < kMinGainSamples) return;
  const float half = 0.5f * static_cast<float>(n);
  float cum = 0.f;
  for (int k = 0; k < kGainBins; ++k) {
    const auto c = static_cast<float>(gain_hist_[static_cast<std::size_t>(k)]);
    if (cum + c >= half) {
      const float frac = c > 0.f ? (half - cum) / c : 0.5f;
      gain_ = static_cast<double>(kRatioLo + (static_cast<float>(k) + frac) / kScale);
      return;
    }
    cum += c;
  }
}

}  // namespace rapport::perception
