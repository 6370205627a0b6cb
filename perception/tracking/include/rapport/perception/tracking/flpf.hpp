// Fuzzy-logic particle filter (thesis Sec. 3.2.1, Fig. 3.8, 3.9): one tracker
// object serves every Track (it holds the rule bases, their workspaces and the
// RNG); the per-track state lives in Track.
//
// Per frame, for each track nearest first: step() (reads the occlusion map:
// pixels claimed by someone else are ignored), then the CALLER draws the
// track's projection into the OcclusionMap with track.label. The tracker
// never draws, so the pipeline decides the order and the labels.
//
// Nothing here allocates, locks or does I/O after init().
//
// Known limit: with no detections FSFI tops out at 0.5 (FaceOpenCVDistance
// = 60 px) and FSC follows the better of FSRI/FSFI, so the weight hardly
// changes as the head hypothesis slides down the body; a person walking in
// close (the head climbing the image) leaves the estimate sagging below the
// head. Detections (the short-cut) remove it.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include <opencv2/core.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/perception/fuzzy/engine.hpp"
#include "rapport/perception/people/occlusion_map.hpp"
#include "rapport/perception/people/projection.hpp"
#include "rapport/perception/tracking/colour_model.hpp"
#include "rapport/perception/tracking/flpf_rule_bases.hpp"
#include "rapport/perception/tracking/particle_rng.hpp"
#include "rapport/perception/tracking/track.hpp"

namespace rapport::perception {

struct FlpfConfig {
  static constexpr int kMaxParticles = 256;
  int particles = 50;     // J (thesis: 50)
  float sigma_px = 30.f;  // propagation noise N(0, sigma) in x and y (thesis: 30 px)
  // Short-cut (Fig. 3.8 step 1): the closest detected face is taken when its
  // head is within beta of the last head and its own weight pi_0 > gamma.
  // 15 px is about half a face width at 2.3 m (f = 400 px): far enough for a
  // walking person at 15 fps, near enough not to jump to a neighbour; nearer
  // than ~2.7 m beta_face_widths gives the larger beta.
  // gamma: the thesis' 0.8 was tuned on its inputs; with SAD stereo and our
  // background a detected face's pi_0 often stays below 0.8, so the short-cut
  // rarely fires, while a lower value lets a neighbour's face capture a track
  // more easily (0.5 chosen on head RMSE and ID switches against 0.3 and 0.8:
  // rapport-eval track tests/scenarios/track_*.toml, with [tracking] gamma
  // varied).
  float beta_px = 15.f;
  float gamma = 0.5f;
  // beta grows with the person: at least this many face widths at the
  // track's depth (a walker near the camera moves a face width in 4 frames).
  float beta_face_widths = 0.6f;
  // A face whose depth differs from the track's by more than this is someone
  // else (6 m/s in depth at 15 fps): no short-cut to it, and FSFI does not
  // measure the particles against it. 0 = off.
  float shortcut_max_dz_m = 0.3f;
  // Not in the thesis: after the weighted mean (no face short-cut), the head
  // is pulled this far (0 = off, 1 = all the way) to where the top of the
  // person's depth silhouette puts it. The fuzzy weights barely change as a
  // head ellipse slides half off a head turned away or partly hidden; the
  // crown at the person's depth does.
  float silhouette_weight = 1.f;
  // A particle's depth is read from pixels within this of the track's last
  // depth (0 = all): a walker moves 0.1 m per frame at 1.5 m/s.
  float depth_gate_m = 0.25f;
  HsvBins bins;
  BodyModel body;
  std::uint64_t seed = 0x9e3779b97f4a7c15ull;
  int histogram_stride = 1;  // the finest sampling grid
  // Ellipses whose area exceeds this many pixels are read on a coarser grid
  // (stride 2, 3, ...) so a near person costs about what a far one does.
  int max_samples_per_ellipse = 700;
  // The estimate weighs particles by OutFSPPDI * (OutFSC * OutFSTI)^weight_exponent
  // (the prior of where the person is expected stays plain). The thesis' plain
  // weighted mean (1) averages a likelihood that is broad vertically (torso
  // and body ratios barely change as the head slides down the body) with the
  // cloud's centre, so the estimate lags and drifts; a power keeps the mean
  // near the best particles while still averaging their noise.
  float weight_exponent = 8.f;
  // The colour models adapt (Eq. 3.12) only when the estimate's observation
  // already resembles them (rho >= this): a drifting estimate would otherwise
  // teach the head model the shirt, the failure that then feeds itself.
  float adapt_min_rho = 0.8f;
  // Colour histograms weigh pixels by the Epanechnikov profile 1 - r^2
  // (Nummiaro et al.): see AccumulateOptions::kernel.
  bool kernel = true;
  // Particles are drawn around the last position plus this fraction of the
  // last frame's motion (0: around the last position, as the thesis). The
  // FSPPDI distance is taken from there too. A walker moves 5-10 px a frame
  // at 1.5 m; without it the estimate trails by about that much.
  float motion_gain = 0.5f;

  Status validate() const;
};

// What step() reads; all of the reference image's size. bins: CV_8UC1 from
// HsvQuantiser::bins(); depth: CV_32FC1 metres, non-finite = no stereo;
// foreground: CV_8UC1 non-zero = foreground; occlusion: labels of the people
// drawn so far this frame (may be null: nobody drawn); gray: CV_8UC1, the
// reference image in grey (the FLPF does not read it; the probabilistic
// tracker's gradient cue does).
struct FrameInputs {
  const cv::Mat* bins = nullptr;
  const cv::Mat* depth = nullptr;
  const cv::Mat* foreground = nullptr;
  const OcclusionMap* occlusion = nullptr;
  const cv::Mat* gray = nullptr;  // last: positional initialisers of the four above stay valid
};

struct StepResult {
  bool valid = false;     // inputs usable and the track active; otherwise the track is untouched
  bool shortcut = false;  // the closest detected face was taken (no particles drawn)
  bool lost = false;      // every weight was 0: position kept
  int evaluated = 0;      // particles weighed (pi_0 is not one of them)
  float pi0 = -1.f;       // the closest face's weight when the short-cut was tried
  float best_weight = 0.f;
  float mean_weight = 0.f;
};

// The observation of one hypothesis (head-centre pixel), Fig. 3.9.
struct ParticleObservation {
  float depth_m = 0.f;  // face-surface depth used for the projection
  float foreground = 0.f, stereo = 0.f, average_deviation_m = 1.f, non_occluded = 0.f;
  float head_rho = 0.f, torso_rho = 0.f, face_distance_px = 60.f, position_distance_px = 0.f;
  float fsri = 0.f, fsfi = 0.f, fsc = 0.f, fsppdi = 0.f, fsti = 0.f;
  float weight = 0.f;  // OutFSC * OutFSPPDI * OutFSTI
};

class FlpfTracker {
 public:
  // The engines of config/fuzzy/FSRI, FSFI, FSC, FSPPDI, FSTI.fcl, checked for
  // the variable names the README lists.
  Status init(const FlpfConfig& config, const hal::StereoCalibration& calib, FlpfRuleBases rules);

  // Starts (or restarts) `track` on a detected face at face_depth_m: position,
  // face rectangle and both colour models from the frame. Keeps id and label.
  // drawn_as: the occlusion-map label the detector drew this person with
  // this frame (FaceReport::label; 0 = none), whose pixels are the track's
  // own: the models are learnt from them, not from what lies around them.
  // Allocates nothing; an unusable depth or frame leaves the track inactive.
  void start(Track& track, const cv::Rect& face, float face_depth_m, const FrameInputs& in,
             std::uint8_t drawn_as = 0) noexcept;

  // One frame of Fig. 3.8 for `track`. detected_faces: this frame's face
  // rectangles (any person's). At most max_particles evaluations (the budget;
  // clamped to [1, config.particles]) particles, plus pi_0 when a face is
  // within beta_px.
  StepResult step(Track& track, const FrameInputs& in, std::span<const cv::Rect> detected_faces,
                  int max_particles = FlpfConfig::kMaxParticles) noexcept;

  // The weight of a hypothesis for `track` now (what step() computes per
  // particle); for tests and diagnostics. detected_heads: head-centre pixels.
  ParticleObservation observe(const Track& track, const FrameInputs& in, cv::Point2f head_px,
                              std::span<const cv::Point2f> detected_heads) noexcept;

  const FlpfConfig& config() const noexcept { return config_; }
  // The particles and weights of the last step() that drew any.
  std::span<const cv::Point2f> particles() const noexcept { return {samples_.data(), drawn_}; }
  std::span<const float> weights() const noexcept { return {weights_.data(), drawn_}; }

 private:
  static constexpr int kMaxFaces = 32;
  using Rng = ParticleRng;
  bool inputs_ok(const FrameInputs& in) const noexcept;
  float measure_depth(cv::Point2f head_px, float last_depth_m, const FrameInputs& in, std::uint8_t self) const noexcept;
  cv::Point2f face_centre(cv::Point2f head_px, float depth_m) const noexcept;
  int stride_for(const Ellipse& e) const noexcept;
  void update_models(Track& track, const FrameInputs& in) noexcept;

  FlpfConfig config_;
  hal::StereoCalibration calib_;
  std::optional<fuzzy::Engine> fsri_, fsfi_, fsc_, fsppdi_, fsti_;
  fuzzy::Workspace ws_fsri_, ws_fsfi_, ws_fsc_, ws_fsppdi_, ws_fsti_;
  std::array<int, 4> in_fsri_{}, in_fsfi_{}, in_fsc_{}, in_fsppdi_{}, in_fsti_{};
  int out_fsri_ = 0, out_fsfi_ = 0, out_fsc_ = 0, out_fsppdi_ = 0, out_fsti_ = 0;
  Rng rng_;
  ColourHistogram head_obs_, torso_obs_;  // scratch, reused per particle
  std::array<cv::Point2f, FlpfConfig::kMaxParticles> samples_{};
  std::array<float, FlpfConfig::kMaxParticles> weights_{}, depths_{};
  std::array<cv::Point2f, kMaxFaces> heads_{};
  std::size_t drawn_ = 0;
  bool ready_ = false;
};

}  // namespace rapport::perception
