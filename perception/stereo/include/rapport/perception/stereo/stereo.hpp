// Disparity and distance images from a rectified stereo pair: the SAD block
// matching of the thesis (our allocation-free Sad, or cv::StereoBM) or
// semi-global matching (cv::StereoSGBM).
#pragma once

#include <cstdint>
#include <string_view>

#include <opencv2/core.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/status.hpp"

namespace rapport::perception {

struct StereoConfig {
  // BlockMatching = cv::StereoBM, SemiGlobal = cv::StereoSGBM, Sad = our SAD
  // block matcher: StereoBM's method with no heap use per frame, as accurate
  // (tests/stereo), and matching the band at the image's edge that StereoBM
  // leaves empty (a quarter of the image at 320 px), hence the default.
  // tests/bench/stereo prints its cost beside StereoBM's.
  enum class Matcher : std::uint8_t { BlockMatching, SemiGlobal, Sad };
  Matcher matcher = Matcher::Sad;
  int num_disparities = 80;  // multiple of 16; 80 px at f=400, b=0.12 reaches 0.6 m
  int block_size = 9;        // odd; SAD window (BM, Sad) or matched block (SGBM)
  int min_disparity = 0;
  int uniqueness_ratio = 10;   // % margin of the best cost over the second best
  int texture_threshold = 10;  // BM, Sad: reject windows with less texture than this
  int speckle_window = 100;    // remove disparity islands smaller than this (0 = off)
  int speckle_range = 2;       // ... whose disparities vary by at most this
                               // (px; cv::StereoBM reads it as 1/16 px)
  int prefilter_cap = 31;      // x-Sobel clipped to +-cap (BM, Sad)
  int disp12_max_diff = 1;     // left-right consistency, px (-1 = off)

  // Sad keeps window sums in int16: block_size^2 * 2 * prefilter_cap < 32767
  // (e.g. block 15 with cap 63, block 21 with cap 31).
  Status validate() const;
};

// "bm", "sgbm", "sad": the names the daemon's config uses.
const char* to_string(StereoConfig::Matcher matcher) noexcept;
// Parses those names; false (and `out` untouched) for anything else.
bool matcher_from_string(std::string_view name, StereoConfig::Matcher& out) noexcept;

// Which image the disparity is measured in. rapport's reference image is the
// RIGHT one (the thesis' convention); Middlebury's ground truth is for the left.
enum class Reference : std::uint8_t { Left, Right };

// Owns the matcher and every buffer. After init() and the first frame,
// compute() reuses its buffers (no per-frame allocation of its own); with
// Matcher::Sad it makes no heap allocation at all, OpenCV's matchers do.
class StereoMatcher {
 public:
  StereoMatcher();
  ~StereoMatcher();
  StereoMatcher(const StereoMatcher&) = delete;
  StereoMatcher& operator=(const StereoMatcher&) = delete;

  Status init(const StereoConfig& config, const hal::StereoCalibration& calib, Reference reference = Reference::Right);

  // left, right: rectified CV_8UC3 (BGR) or CV_8UC1 images of the calibrated size.
  Status compute(const cv::Mat& left, const cv::Mat& right);

  // CV_32F, pixels of the reference image; NaN where no match was found.
  const cv::Mat& disparity() const noexcept { return disparity_; }
  // CV_32F metres, Z = f*b/d; NaN where the disparity is unknown (never 0).
  const cv::Mat& depth() const noexcept { return depth_; }
  // Fraction of pixels with a valid disparity in the last frame.
  double density() const noexcept { return density_; }
  // The reference image's columns that can be matched at depth_m: where the
  // other camera sees what stands there, less the window's margins (and,
  // for StereoBM and SGBM, the band they leave unmatched). Nothing outside
  // holds stereo at that depth, so a ratio of pixels with stereo counts
  // only these.
  cv::Range columns_seen(double depth_m) const noexcept;

  const StereoConfig& config() const noexcept { return config_; }
  Reference reference() const noexcept { return reference_; }

 private:
  struct Impl;
  Impl* impl_ = nullptr;  // OpenCV matcher objects, kept out of this header
  StereoConfig config_;
  Reference reference_ = Reference::Right;
  double fb_ = 0.0;  // fx * baseline
  cv::Mat gray_left_, gray_right_, flip_left_, flip_right_, raw_, raw_flipped_;
  cv::Mat disparity_, depth_;
  double density_ = 0.0;
};

// Bad-pixel rates against a ground-truth disparity (0 = unknown in truth).
struct DisparityScore {
  double bad1 = 0.0;          // |d - gt| > 1 px, unmatched counted as bad
  double bad2 = 0.0;          // |d - gt| > 2 px, unmatched counted as bad
  double bad1_matched = 0.0;  // the same over matched pixels only
  double bad2_matched = 0.0;
  double density = 0.0;  // matched / truth pixels
  std::int64_t pixels = 0;
};
DisparityScore score_disparity(const cv::Mat& disparity, const cv::Mat& truth_disparity, int border = 0);

}  // namespace rapport::perception
