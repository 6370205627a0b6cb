// Colour + depth background model learnt over the first frames (thesis
// 3.2.1 "Background Extraction", after Harville, Gordon & Woodfill 2001,
// "Foreground segmentation using adaptive mixture models in color and depth").
//
// One Gaussian per pixel and feature after learning: a mixture multiplies
// the memory traffic, the real cost (at 640x480 the per-frame loop is bound
// by memory bandwidth, not arithmetic). Harville's point, that the
// background is the farthest stable depth, is kept where it matters: the
// learning phase keeps two depth modes and takes the farther, and after it
// a depth that stays farther than the background heals it (README.md).
// Features:
//   * intensity S = B+G+R and chromaticity (r, g) = (R, G) / S, so a global
//     lighting gain moves S only; S is compared after dividing out a gain
//     tracked every frame (median intensity ratio over background pixels);
//   * depth Z (metres) with its learnt variance and the fraction of learning
//     frames in which the pixel had a valid depth (stereo validity).
// Depth speaks first where both sides know it; colour decides where either
// side does not; an unknown current depth (NaN) is never evidence of anything.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/status.hpp"

namespace rapport::perception {

struct BackgroundConfig {
  int learn_frames = 30;  // frames used to learn the model at start (2 s at 15 fps)

  // Colour. A feature is foreground when its deviation exceeds BOTH the
  // learnt spread times `*_sigmas` and the absolute floor: the learnt spread
  // of a static scene is just sensor noise, too tight for real use.
  float luma_sigmas = 4.0f;      // intensity deviation, in learnt sigmas
  float luma_floor = 12.0f;      // ... and at least this many grey levels (per channel mean)
  float luma_relative = 0.15f;   // ... plus this fraction of the expected intensity
                                 //     (local lighting that the global gain does not explain)
  float chroma_sigmas = 4.0f;    // chromaticity distance, in learnt sigmas
  float chroma_floor = 0.025f;   // ... and at least this distance in (r, g)
  float dark_intensity = 30.0f;  // mean grey level below which chromaticity is noise: luma only
  // Where depth matches the background, colour must differ by this factor
  // more than usual to call the pixel foreground (a flat object on a wall).
  float depth_match_colour_factor = 2.0f;
  // Nearer depth whose colour is within this fraction of the tolerance of the
  // background's: the stereo window's overhang past an object's edge
  // ("foreground fattening"), not the object. 0 disables; 0.3 lifts StereoBM
  // precision but costs more recall than it gains in the synthetic walk-in
  // test (tests/background, colour-matched clothes; it prints both), so it is
  // off.
  float nearer_colour_same = 0.0f;

  // Depth. The stereo error grows with Z^2 (dZ = Z^2 / (f b) * dd), so the
  // tolerance is depth_sigmas * max(learnt sigma, depth_sigma_per_m2 * Z^2,
  // depth_floor_m); the default per m^2 is the stereo's own error.
  float depth_sigmas = 3.0f;
  float depth_sigma_per_m2 = hal::kStereoErrorPerM2;
  float depth_floor_m = 0.03f;
  // A pixel's background depth is reliable when it was valid in at least this
  // fraction of the learning frames (textureless surfaces rarely match).
  float min_depth_validity = 0.5f;
  // Harville's trick: where the background depth is unknown but the current
  // depth is valid and nearer than this, something textured has come in
  // front. Below the floor-horizon distance of a 1.2 m high camera (~4 m).
  float unknown_background_near_m = 3.5f;

  // Adaptation, per frame, at pixels classified background only (foreground
  // is never absorbed, so people standing still stay foreground).
  float adapt_rate = 0.005f;  // mean/variance update rate (~13 s at 15 fps)
  bool track_gain = true;     // follow a global lighting gain

  // Ghosts heal (Harville: the background is the farthest stable depth).
  // Nothing stands behind the background, so a valid depth farther than the
  // learnt one, for this many frames with no valid depth at or nearer than
  // it in between, means the model learnt something that has gone (someone
  // present while it learnt): the pixel takes the new depth and colour.
  // 0 disables.
  int heal_frames = 30;
  // A pixel seeded anew (healed, or forgotten by forget()) learns at
  // 1/(n+1) for its first n background frames, as in learning, then at
  // adapt_rate; its colour is no evidence until this many frames.
  int colour_frames = 5;
  // A forgotten pixel (forget()) with no valid depth is foreground for up
  // to this many frames -- the person is still there -- unless its depth
  // shows the surface behind first; forget() again renews it.
  int forget_hold_frames = 30;
  bool morphology = true;  // 3x3 open then close of the mask

  Status validate() const;
};

class BackgroundModel {
 public:
  // Allocates everything; apply() then allocates nothing.
  Status init(const BackgroundConfig& config, cv::Size size);

  // bgr: CV_8UC3 reference image; depth: CV_32FC1 metres, NaN = unmatched
  // (unknown), or an empty Mat for colour only. Learns during the first
  // learn_frames frames, then classifies and adapts.
  Status apply(const cv::Mat& bgr, const cv::Mat& depth);

  bool ready() const noexcept { return initialised_ && learnt_ >= config_.learn_frames; }
  int frames_learnt() const noexcept { return learnt_; }
  // CV_8UC1, 255 = foreground, 0 = background; all 0 while learning.
  const cv::Mat& foreground() const noexcept { return mask_; }
  double foreground_fraction() const noexcept { return fraction_; }
  // Lighting gain of the last frame relative to the learning phase.
  double gain() const noexcept { return gain_; }
  const BackgroundConfig& config() const noexcept { return config_; }
  cv::Size size() const noexcept { return size_; }
  void reset() noexcept;  // relearn from the next frame

  // Unlearns what the model took for background where `mask` (CV_8UC1 of
  // size(), nonzero) is set inside `roi` and the last frame's foreground is
  // not: a person who stood there while it learnt. Those pixels get the background depth `far_z_m` (the surface
  // behind them, found beside them), are foreground where their depth is
  // unknown for forget_hold_frames, and relearn their colour once they are
  // background. No allocation.
  void forget(const cv::Mat& mask, cv::Rect roi, float far_z_m) noexcept;
  // Renews the hold of the pixels under `mask` that forget() took and that
  // still hold (a forgotten person still there); touches no other pixel.
  void renew(const cv::Mat& mask, cv::Rect roi) noexcept;
  std::int64_t healed_pixels() const noexcept { return healed_; }  // since init/reset

  // One pixel's learnt depth, for evaluations and tests (z 0: none seen).
  struct PixelDepth {
    float z = 0.f, sigma = 0.f, validity = 0.f, age = 0.f;
  };
  PixelDepth depth_at(int x, int y) const noexcept;

 private:
  void learn(const cv::Mat& bgr, const cv::Mat& depth) noexcept;
  void learn_depth(std::size_t i, float z) noexcept;
  void finish_learning() noexcept;
  void estimate_gain(const cv::Mat& bgr) noexcept;
  void classify(const cv::Mat& bgr, const cv::Mat& depth) noexcept;
  void row_features(const std::uint8_t* bgr_row) noexcept;  // into row_s_, row_r_, row_g_

  // Per-pixel state, one plane per feature (structure of arrays, so the
  // classification loop vectorises): running means and variances. While
  // learning the variances hold Welford sums of squares and depth_valid the
  // count of valid depth samples; after it, variances and the fraction.
  struct Planes {
    std::vector<float> s, var_s;     // intensity B+G+R, gain-normalised
    std::vector<float> r, g, var_c;  // chromaticity; var_c = E[dr^2 + dg^2]
    std::vector<float> z, var_z;     // depth, metres; z <= 0: none seen yet
    std::vector<float> depth_valid;  // fraction of frames with valid depth
    std::vector<float> age;          // background frames since seeded (capped)
    std::vector<float> farther;      // frames of valid depth farther than z (heal)
  };

  // The second depth mode while learning, and each pixel's valid samples.
  struct ModeB {
    std::vector<float> z, ss, n, valid;
  };

  BackgroundConfig config_;
  cv::Size size_;
  bool initialised_ = false;
  int learnt_ = 0;
  double gain_ = 1.0;
  double fraction_ = 0.0;
  std::int64_t healed_ = 0;
  float mature_age_ = 0.f;  // 1 / adapt_rate: a learnt pixel's age
  Planes model_;
  ModeB learning_;
  std::size_t stride_ = 0;                    // plane row length, padded
  std::vector<float> row_s_, row_r_, row_g_;  // one row's features
  std::vector<float> row_z_;                  // one row's depth (zeros: colour only)
  std::vector<std::uint8_t> row_out_;
  std::vector<float> inv_count_;  // 1/k, k = 0..learn_frames: Welford without division
  cv::Mat mask_, raw_, work_, tmp_;
  std::vector<std::uint32_t> gain_hist_;
};

}  // namespace rapport::perception
