// The probabilistic tracker (thesis Sec. 3.1): Condensation over the 3D head
// centre and its velocity, particles weighed by colour and depth of the head
// and torso ellipses (Eq. 3.4-3.7, the depth cue's spread widened by the
// stereo confidence lambda) and by how well the head ellipse's border lies on
// image edges (Eq. 3.8-3.9); pi = P_cd(head) P_cd(torso) phi (Eq. 3.10).
//
// The frame protocol is FlpfTracker's, plus begin_frame(): once per frame
// begin_frame(), then for each track nearest first step() and the CALLER
// draws the track's projection into the OcclusionMap with track.label.
//
// Unlike the FLPF, the particle sets persist between frames (Condensation
// resamples rather than redraws around the estimate); they live here, one set
// per occlusion label 1..kMaxTracks, so Track stays plain data. A track whose
// slot holds another track's set (relabelled, or started by the FLPF) gets a
// fresh set around its current state at its first step.
//
// Nothing here allocates, locks or does I/O after init().
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>

#include <opencv2/core.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/perception/people/projection.hpp"
#include "rapport/perception/tracking/colour_model.hpp"
#include "rapport/perception/tracking/flpf.hpp"  // FrameInputs, StepResult
#include "rapport/perception/tracking/particle_rng.hpp"
#include "rapport/perception/tracking/track.hpp"

namespace rapport::perception {

struct CondensationConfig {
  static constexpr int kMaxParticles = 256;
  static constexpr int kMaxBorderSamples = 64;
  int particles = 50;  // N (the thesis saw no gain above 100)
  // Eq. 3.4, 3.7, 3.9 (thesis: 0.2, 0.1 m, 0.3).
  float sigma_c = 0.2f;
  float sigma_z_m = 0.1f;
  float sigma_g = 0.3f;
  // Eq. 3.5 averages depths clamped to this of the hypothesis' surface (see
  // measure() in condensation.cpp): a robust mean, where the thesis' plain
  // one lets the background behind a head's border drag the set away.
  float depth_clip_m = 0.3f;
  float frame_interval_s = 1.f / 15.f;  // dt of the constant-velocity model
  // w(t-1) of Eq. 3.3 per frame. Z gets more: stereo depth is the coarsest
  // coordinate and people mostly walk towards or away from the robot.
  float sigma_pos_xy_m = 0.04f;
  float sigma_pos_z_m = 0.05f;
  float sigma_vel_mps = 0.08f;
  // The velocity decays by this factor per frame before its noise (A of Eq.
  // 3.3 with 1 = the thesis' constant velocity): less keeps a velocity that
  // a few lucky particles picked up from running the set off the person.
  float velocity_decay = 0.9f;
  // Velocities beyond this are clamped: nobody indoors moves their head at
  // 3 m/s, and an unbounded random walk would let a few particles fly off.
  float max_speed_mps = 3.f;
  // The spread of a new set around the detected head; the velocity is
  // unknown at start, so it spans walking speeds.
  float init_sigma_pos_m = 0.03f;
  float init_sigma_vel_mps = 0.4f;
  // The early stop of Sec. 3.1: a particle whose head colour term
  // exp(-d^2 / 2 sigma_c^2) is below this gets weight 0 without its torso and
  // gradient terms. Colour only, because the depth term's spread depends on
  // lambda over all particles of the frame (Eq. 3.6), known after the loop.
  // 1e-3 is rho < ~0.45 at sigma_c = 0.2, where even perfect depth and
  // gradient leave the particle ~100x below one on the person.
  float early_stop_head = 1e-3f;
  // Border points of the head ellipse for Eq. 3.8, and the Sobel magnitude
  // below which an edge is too weak for its direction to mean anything: such
  // points count as |n.g| scaled by magnitude / floor instead of a random
  // unit vector's |cos| (~0.64 on noise, which would blur the cue).
  int border_samples = 32;
  float gradient_floor = 40.f;  // 3x3 Sobel on 8-bit grey: a 10-level step
  // A detected face whose head is within reseed_gate_px of the predicted head
  // and whose depth is within reseed_gate_m of the predicted face depth
  // re-seeds this fraction of the evaluated particles around the face's 3D
  // head (see step()).
  float reseed_gate_px = 20.f;
  float reseed_gate_m = 0.5f;
  float reseed_fraction = 0.25f;
  // Colour models adapt (alpha = 1 - rho, Eq. 3.12) only when the estimate's
  // observation already resembles them, the guard the thesis puts as
  // pi_E[S] > pi_T; see FlpfConfig::adapt_min_rho for why.
  float adapt_min_rho = 0.8f;
  // The thesis' probabilistic tracker ignores the background model (Sec.
  // 3.2 adds it); with this set, colour counts foreground pixels only.
  bool use_foreground = false;
  int max_samples_per_ellipse = 700;  // coarser grid above, as the FLPF
  HsvBins bins;
  BodyModel body;
  std::uint64_t seed = 0x2545f4914f6cdd1dull;

  Status validate() const;
};

// One hypothesis' measurements and terms (what step() computes per particle).
// Pixel counts are of the sampled grid times stride^2, i.e. image pixels.
struct CondensationObservation {
  cv::Point2f head_px{};
  float face_depth_m = 0.f;                     // of the hypothesis: Z - head_depth_m / 2
  float surface_depth_m = 0.f;                  // what mu_z should read: Z - 0.8 head_depth_m / 2
  float head_rho = 0.f, torso_rho = 0.f;        // Bhattacharyya vs the track's models
  float head_mu_z_m = NAN, torso_mu_z_m = NAN;  // Eq. 3.5; NaN without stereo
  int head_pixels = 0, head_stereo = 0;         // non-occluded, and of those with stereo
  int torso_pixels = 0, torso_stereo = 0;
  float fitting = 1.f;  // Eq. 3.8: 0 = the border lies on edges
  float head_term = 0.f, torso_term = 0.f, gradient_term = 0.f;
  float weight = 0.f;            // head_term * torso_term * gradient_term
  float log_weight = -INFINITY;  // its log, which step() weighs by
  bool early_stopped = false;    // torso and gradient not computed
};

class CondensationTracker {
 public:
  // Labels 1..kMaxTracks (PeopleDetector::kFirstNewLabel - 1) own a set each.
  static constexpr int kMaxTracks = 8;

  Status init(const CondensationConfig& config, const hal::StereoCalibration& calib);

  // Once per frame before any step(): the Sobel gradients of in.gray. A
  // missing or wrong-sized gray image turns the gradient cue off (phi = 1)
  // for this frame's steps.
  void begin_frame(const FrameInputs& in) noexcept;

  // Starts (or restarts) `track` on a detected face at face_depth_m: the
  // head, both colour models and a new particle set in the track's label's
  // slot. Keeps id and label. A label outside 1..kMaxTracks, an unusable depth
  // or frame leaves the track inactive. drawn_as: as FlpfTracker::start.
  void start(Track& track, const cv::Rect& face, float face_depth_m, const FrameInputs& in,
             std::uint8_t drawn_as = 0) noexcept;

  // One Condensation step for `track`: predict, re-seed from a near
  // detection, weigh at most max_particles particles (clamped to [1,
  // config.particles]; evenly spread over the set, which systematic
  // resampling keeps in order), estimate, resample the full set from them,
  // adapt the models. Weights are compared in logs, relative to the best, so
  // a set that slid off still climbs back; only when every particle stops
  // early (no colour like the track's near it) is the frame lost: the track
  // keeps its state and the set is re-seeded around it, wider each frame.
  StepResult step(Track& track, const FrameInputs& in, std::span<const cv::Rect> detected_faces,
                  int max_particles = CondensationConfig::kMaxParticles) noexcept;

  // The terms of a head-centre hypothesis (camera frame, metres) for `track`
  // with depth confidences lambda_h, lambda_t; for tests and diagnostics.
  CondensationObservation observe(const Track& track, const FrameInputs& in, cv::Point3f head_m, float lambda_h = 1.f,
                                  float lambda_t = 1.f) noexcept;

  const CondensationConfig& config() const noexcept { return config_; }
  // The set of `label` after the last step (resampled, so equal weights).
  std::span<const cv::Point3f> particles(std::uint8_t label) const noexcept;
  // The confidences of the last step (Eq. 3.6, head and torso).
  float lambda_head() const noexcept { return lambda_h_; }
  float lambda_torso() const noexcept { return lambda_t_; }

 private:
  using Rng = ParticleRng;
  struct Slot {
    std::array<cv::Point3f, CondensationConfig::kMaxParticles> pos{}, vel{};  // head centre, m and m/s
    int id = 0;
    bool valid = false;
    int misses = 0;  // consecutive steps where every particle stopped early
    Rng rng;
  };
  // What one pass over an ellipse gathers.
  struct EllipseStats {
    float rho = 0.f, mu_z = NAN;
    int total = 0, pixels = 0, stereo = 0;  // in the image; non-occluded; with stereo
  };

  bool inputs_ok(const FrameInputs& in) const noexcept;
  Slot* slot_for(const Track& track) noexcept;
  // A new set around the track's state, the init spread times `spread`.
  void seed_slot(Slot& slot, const Track& track, float spread) noexcept;
  cv::Point2f project(cv::Point3f head_m) const noexcept;
  float face_depth_of(cv::Point3f head_m) const noexcept { return head_m.z - 0.5f * config_.body.head_depth_m; }
  int stride_for(const Ellipse& e) const noexcept;
  EllipseStats measure(const Ellipse& e, const ColourHistogram& model, ColourHistogram& obs, const FrameInputs& in,
                       std::uint8_t self, float surface_m) const noexcept;
  float fitting(const Ellipse& e, const FrameInputs& in, std::uint8_t self) const noexcept;
  // The measurements of a hypothesis; the terms need lambda, so finish() adds them.
  CondensationObservation measure_hypothesis(const Track& track, const FrameInputs& in, cv::Point3f head_m,
                                             bool allow_early_stop) noexcept;
  void finish(CondensationObservation& o, float lambda_h, float lambda_t) const noexcept;
  void update_models(Track& track, const CondensationObservation& at_estimate) noexcept;

  CondensationConfig config_;
  hal::StereoCalibration calib_;
  std::array<Slot, kMaxTracks> slots_{};
  // Sobel of the frame's gray image, interleaved (gx, gy) so a border point
  // reads one cache line.
  cv::Mat grad_;
  const void* grad_source_ = nullptr;  // gray data the gradients are of
  std::array<float, CondensationConfig::kMaxBorderSamples> cos_{}, sin_{};
  ColourHistogram head_obs_, torso_obs_;  // scratch, reused per particle
  // The evaluated particles of the current step and their measurements.
  std::array<cv::Point3f, CondensationConfig::kMaxParticles> eval_pos_{}, eval_vel_{};
  std::array<CondensationObservation, CondensationConfig::kMaxParticles> obs_{};
  std::array<double, CondensationConfig::kMaxParticles> rel_{};  // weights relative to the best
  EllipseStats est_head_{}, est_torso_{};                        // of the last measure_hypothesis, for the model update
  bool gradients_ = false;                                       // this frame's step() has gradients
  float lambda_h_ = 0.f, lambda_t_ = 0.f;
  bool ready_ = false;
};

}  // namespace rapport::perception
