// Single-target face/head trackers the evaluation compares the FLPF with
// (thesis Sec. 3.2.3, Table 3.4), given the same inputs and the same
// initialisation (a detected face rectangle and the head centre the detector
// derived from it):
//  * "nummiaro": colour particle filter after Nummiaro, Koller-Meier and
//    Van Gool (2003), on our HSV bin image and ColourHistogram; no depth.
//  * "camshift": cv::CamShift on the back-projection of the start face's
//    hue(-saturation) histogram, the OpenCV form of Comaniciu's mean shift.
//  * "csrt", "kcf": opencv_contrib's cv::TrackerCSRT and cv::TrackerKCF.
//
// Every tracker reports the head centre the ground truth has: the centre of
// its own rectangle plus the start's head-minus-rectangle offset, scaled by
// how its rectangle's width has changed since then.
//
// Real time: the Nummiaro filter allocates nothing after construction (fixed
// particle arrays). The OpenCV-based trackers allocate inside OpenCV on every
// update (CSRT and KCF build their feature maps and FFTs per frame); they are
// baselines for the evaluation tool, not pipeline stages.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include <opencv2/core.hpp>

#include "rapport/hal/status.hpp"
#include "rapport/perception/tracking/colour_model.hpp"

namespace rapport::perception {

// One frame, in the reference image. bgr: CV_8UC3. bins: CV_8UC1 of the same
// size, HsvQuantiser::bins() of bgr with NummiaroConfig::bins' layout. Only
// "nummiaro" reads bins (it shares the pipeline's one quantisation per
// frame); the others read bgr.
struct BaselineInputs {
  const cv::Mat* bgr = nullptr;
  const cv::Mat* bins = nullptr;
};

struct BaselineEstimate {
  bool ok = false;        // false: no estimate this frame (lost, bad input, not started); the rest is the last one
  cv::Rect face_rect{};   // the tracker's own rectangle (not clipped to the image)
  cv::Point2f head_px{};  // head-ellipse centre, comparable with PersonTruth::head_px
};

struct NummiaroConfig {
  static constexpr int kMaxParticles = 256;
  int particles = 50;  // as the FLPF (thesis: 50)
  // Likelihood exp(-(1 - rho) / (2 sigma^2)) of a particle whose region has
  // Bhattacharyya coefficient rho with the model (Nummiaro et al.: 0.1-0.2).
  float sigma = 0.15f;
  // Propagation noise per frame, in units of the particle's current head
  // half-width (position, velocity) or as a log scale factor (scale), so a
  // far and a near face diffuse alike. The state is (x, y, vx, vy, s): a
  // constant-velocity model, as theirs.
  float position_noise = 0.25f;
  float velocity_noise = 0.10f;
  float scale_noise = 0.03f;
  float min_scale = 0.5f, max_scale = 2.0f;  // of the start's head size
  // The head ellipse from the face rectangle, as half-axes per face width and
  // height: the body model's 20 x 30 cm head over the 17 x 21 cm brow-to-chin
  // rectangle a detector reports. Centred on the start's head_px.
  float head_half_width_per_face = 0.588f;
  float head_half_height_per_face = 0.714f;
  // Model update q = (1 - alpha) q + alpha p(E[s]) when the estimate's rho
  // reaches adapt_min_rho (their pi_T); alpha = 0 keeps the start's model.
  float adapt_alpha = 0.1f;
  float adapt_min_rho = 0.9f;
  HsvBins bins;  // must be the layout the bin image was quantised with
  // Ellipses with more pixels are read on a coarser grid (stride 2, 3, ...)
  // so a near face costs about what a far one does, as in the FLPF.
  int max_samples_per_ellipse = 700;
  std::uint64_t seed = 0x2545f4914f6cdd1dull;  // restarted from on every start()

  Status validate() const;
};

struct CamShiftConfig {
  // OpenCV's camshift sample uses 16 hue bins and hue only
  // (saturation_bins = 1). Hue alone cannot tell skin from beige walls, wood
  // or a brown floor: in the synthetic room the wall's hue (14-21 in 8-bit
  // OpenCV HSV) is the face's (9-13) but its saturation (~43) is not (~112),
  // and a hue-only CamShift spreads over the wall within a few frames. 8
  // saturation bins of 32 keep the face, floor (~78) and wall apart.
  int hue_bins = 16;
  int saturation_bins = 8;
  // Pixels outside S >= s_min, v_min <= V <= v_max (8-bit HSV) have no
  // trustworthy hue: left out of the histogram and the back-projection.
  int s_min = 30, v_min = 10, v_max = 255;
  int max_iterations = 10;
  double epsilon_px = 1.0;

  Status validate() const;
};

struct BaselineConfig {
  NummiaroConfig nummiaro;
  CamShiftConfig camshift;
};

class BaselineTracker {
 public:
  virtual ~BaselineTracker();
  virtual const char* name() const noexcept = 0;
  // (Re)starts on `face`, the detected face rectangle, whose head-ellipse
  // centre the detector put at head_px. An error (bad image, empty face)
  // leaves the tracker stopped: update() then reports ok = false.
  virtual Status start(const BaselineInputs& in, const cv::Rect& face, cv::Point2f head_px) = 0;
  virtual BaselineEstimate update(const BaselineInputs& in) = 0;

  BaselineTracker(const BaselineTracker&) = delete;
  BaselineTracker& operator=(const BaselineTracker&) = delete;

 protected:
  BaselineTracker() = default;
};

// The kinds make_baseline_tracker accepts: "nummiaro", "camshift", "csrt", "kcf".
std::span<const std::string_view> baseline_kinds() noexcept;

// A tracker of `kind`; an unknown kind or an invalid configuration is an
// error naming the problem (and, for the kind, the accepted ones).
Result<std::unique_ptr<BaselineTracker>> make_baseline_tracker(std::string_view kind,
                                                               const BaselineConfig& config = {});

}  // namespace rapport::perception
