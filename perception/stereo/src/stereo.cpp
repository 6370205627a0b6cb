#include "rapport/perception/stereo/stereo.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>

#include "sad_matcher.hpp"

namespace rapport::perception {

struct StereoMatcher::Impl {
  cv::Ptr<cv::StereoMatcher> opencv;  // BlockMatching, SemiGlobal
  detail::SadMatcher sad;             // Sad
  bool ready = false;
};

namespace {

// BGR to grey bit-exact with cv::cvtColor in OpenCV 4.x (0.114, 0.587, 0.299
// in 15-bit fixed point, summing to 1), written out so that the per-frame
// path never enters OpenCV's thread pool, which allocates its tasks (6 per
// 640x480 frame with two threads).
const cv::Mat& gray_of(const cv::Mat& in, cv::Mat& buf) noexcept {
  if (in.type() == CV_8UC1) return in;
  for (int y = 0; y < in.rows; ++y) {
    const std::uint8_t* s = in.ptr<std::uint8_t>(y);
    std::uint8_t* d = buf.ptr<std::uint8_t>(y);
    for (int x = 0; x < in.cols; ++x, s += 3)
      d[x] = static_cast<std::uint8_t>((s[0] * 3735 + s[1] * 19235 + s[2] * 9798 + (1 << 14)) >> 15);
  }
  return buf;
}

constexpr struct {
  StereoConfig::Matcher matcher;
  const char* name;
} kMatcherNames[] = {{StereoConfig::Matcher::BlockMatching, "bm"},
                     {StereoConfig::Matcher::SemiGlobal, "sgbm"},
                     {StereoConfig::Matcher::Sad, "sad"}};

}  // namespace

const char* to_string(StereoConfig::Matcher matcher) noexcept {
  for (const auto& m : kMatcherNames)
    if (m.matcher == matcher) return m.name;
  return "?";
}

bool matcher_from_string(std::string_view name, StereoConfig::Matcher& out) noexcept {
  for (const auto& m : kMatcherNames)
    if (name == m.name) {
      out = m.matcher;
      return true;
    }
  return false;
}

Status StereoConfig::validate() const {
  if (num_disparities <= 0 || num_disparities % 16 != 0)
    return Status::error("num_disparities must be a positive multiple of 16");
  if (block_size < 3 || block_size % 2 == 0 || block_size > 63)
    return Status::error("block_size must be odd, between 3 and 63");
  if (matcher == Matcher::BlockMatching && block_size < 5)
    return Status::error("block_size must be at least 5 for block matching");
  if (uniqueness_ratio < 0 || uniqueness_ratio > 100)
    return Status::error("uniqueness_ratio must be between 0 and 100");
  if (prefilter_cap < 1 || prefilter_cap > 63) return Status::error("prefilter_cap must be between 1 and 63");
  if (matcher == Matcher::Sad && block_size * block_size * 2 * prefilter_cap >= 32767)
    return Status::error("block_size^2 * 2 * prefilter_cap must stay below 32767 for the SAD matcher");
  return Status::ok();
}

StereoMatcher::StereoMatcher() : impl_(new Impl) {}
StereoMatcher::~StereoMatcher() { delete impl_; }

Status StereoMatcher::init(const StereoConfig& config, const hal::StereoCalibration& calib, Reference reference) {
  if (auto s = config.validate(); !s) return s;
  if (auto s = calib.validate(); !s) return s;
  config_ = config;
  reference_ = reference;
  fb_ = calib.fx * calib.baseline_m;
  impl_->ready = false;
  impl_->opencv.reset();
  const cv::Size size = calib.image_size;
  if (config.matcher == StereoConfig::Matcher::Sad) {
    if (auto s = impl_->sad.init(config, size, reference); !s) return s;
  } else if (config.matcher == StereoConfig::Matcher::BlockMatching) {
    auto bm = cv::StereoBM::create(config.num_disparities, config.block_size);
    bm->setPreFilterCap(config.prefilter_cap);
    bm->setTextureThreshold(config.texture_threshold);
    bm->setUniquenessRatio(config.uniqueness_ratio);
    bm->setSpeckleWindowSize(config.speckle_window);
    bm->setSpeckleRange(config.speckle_range);
    bm->setDisp12MaxDiff(config.disp12_max_diff);
    bm->setMinDisparity(config.min_disparity);
    impl_->opencv = bm;
  } else {
    const int cn = 1;
    const int p1 = 8 * cn * config.block_size * config.block_size;
    auto sgbm = cv::StereoSGBM::create(config.min_disparity, config.num_disparities, config.block_size, p1, 4 * p1,
                                       config.disp12_max_diff, config.prefilter_cap, config.uniqueness_ratio,
                                       config.speckle_window, config.speckle_range, cv::StereoSGBM::MODE_SGBM);
    impl_->opencv = sgbm;
  }
  gray_left_.create(size, CV_8UC1);
  gray_right_.create(size, CV_8UC1);
  flip_left_.create(size, CV_8UC1);
  flip_right_.create(size, CV_8UC1);
  raw_.create(size, CV_16SC1);
  raw_flipped_.create(size, CV_16SC1);
  disparity_.create(size, CV_32FC1);
  depth_.create(size, CV_32FC1);
  impl_->ready = true;
  return Status::ok();
}

cv::Range StereoMatcher::columns_seen(double depth_m) const noexcept {
  const int w = disparity_.cols, r = config_.block_size / 2, shift = config_.min_disparity;
  const int nd = config_.num_disparities;
  // Counted from the side the target's matches lie towards (+x for the
  // right reference): OpenCV's matchers leave the whole range's band.
  int far_side = r + std::max(0, shift + nd - 1);
  if (config_.matcher == StereoConfig::Matcher::Sad) {
    // SadMatcher takes a winner only with a neighbour on both sides within
    // what the target holds; the winner is the whole disparity at or next
    // to d, and the columns are those of the smaller.
    const double d = depth_m > 0.0 ? fb_ / depth_m - static_cast<double>(shift) : 0.0;
    const int need = d < static_cast<double>(nd) ? static_cast<int>(std::floor(d)) + 1 : nd - 1;
    far_side = r + std::max(0, shift + std::clamp(need, 2, nd - 1));
  }
  const int near_side = r + std::max(0, -shift);
  const int first = reference_ == Reference::Right ? near_side : far_side;
  const int end = w - (reference_ == Reference::Right ? far_side : near_side);
  return end > first ? cv::Range(first, end) : cv::Range(0, 0);
}

Status StereoMatcher::compute(const cv::Mat& left, const cv::Mat& right) {
  if (!impl_->ready) return Status::error("StereoMatcher::compute before init");
  if (left.size() != disparity_.size() || right.size() != disparity_.size())
    return Status::error("stereo pair size does not match the calibration");
  const auto supported = [](const cv::Mat& m) { return m.type() == CV_8UC1 || m.type() == CV_8UC3; };
  if (!supported(left) || !supported(right)) return Status::error("stereo pair must be CV_8UC1 or CV_8UC3");
  const cv::Mat& gray_left = gray_of(left, gray_left_);
  const cv::Mat& gray_right = gray_of(right, gray_right_);
  if (config_.matcher == StereoConfig::Matcher::Sad) {
    impl_->sad.compute(gray_left, gray_right, raw_);  // measures in the reference image directly
  } else if (reference_ == Reference::Left) {
    impl_->opencv->compute(gray_left, gray_right, raw_);
  } else {
    // Mirroring swaps the roles: the right image becomes a "left" reference
    // whose matches lie to its right, exactly what the matcher searches.
    cv::flip(gray_right, flip_left_, 1);
    cv::flip(gray_left, flip_right_, 1);
    impl_->opencv->compute(flip_left_, flip_right_, raw_flipped_);
    cv::flip(raw_flipped_, raw_, 1);
  }

  // Fixed point with 4 fractional bits (sub-pixel); below min_disparity = no match.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int invalid_below = config_.min_disparity * 16;
  const float fb = static_cast<float>(fb_);
  std::int64_t valid = 0;
  for (int y = 0; y < raw_.rows; ++y) {
    const std::int16_t* r = raw_.ptr<std::int16_t>(y);
    float* d = disparity_.ptr<float>(y);
    float* z = depth_.ptr<float>(y);
    for (int x = 0; x < raw_.cols; ++x) {
      if (r[x] <= invalid_below || r[x] <= 0) {
        d[x] = nan;
        z[x] = nan;
      } else {
        d[x] = static_cast<float>(r[x]) * (1.0f / 16.0f);
        z[x] = fb / d[x];
        ++valid;
      }
    }
  }
  density_ = static_cast<double>(valid) / static_cast<double>(raw_.total());
  return Status::ok();
}

DisparityScore score_disparity(const cv::Mat& disparity, const cv::Mat& truth, int border) {
  DisparityScore s;
  std::int64_t matched = 0, bad1 = 0, bad2 = 0, bad1m = 0, bad2m = 0;
  for (int y = border; y < truth.rows - border; ++y) {
    const float* d = disparity.ptr<float>(y);
    const float* t = truth.ptr<float>(y);
    for (int x = border; x < truth.cols - border; ++x) {
      if (!(t[x] > 0.f)) continue;
      ++s.pixels;
      if (std::isnan(d[x])) {
        ++bad1;
        ++bad2;
        continue;
      }
      ++matched;
      const float e = std::fabs(d[x] - t[x]);
      if (e > 1.f) {
        ++bad1;
        ++bad1m;
      }
      if (e > 2.f) {
        ++bad2;
        ++bad2m;
      }
    }
  }
  if (s.pixels) {
    s.bad1 = static_cast<double>(bad1) / static_cast<double>(s.pixels);
    s.bad2 = static_cast<double>(bad2) / static_cast<double>(s.pixels);
    s.density = static_cast<double>(matched) / static_cast<double>(s.pixels);
  }
  if (matched) {
    s.bad1_matched = static_cast<double>(bad1m) / static_cast<double>(matched);
    s.bad2_matched = static_cast<double>(bad2m) / static_cast<double>(matched);
  }
  return s;
}

}  // namespace rapport::perception
