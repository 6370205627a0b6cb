// The allocation-free SAD matcher (StereoConfig::Matcher::Sad): heap use,
// references, sub-pixel accuracy, each filter of StereoBM's method, sizes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "rapport/perception/stereo/stereo.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "synthetic_pair.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

StereoConfig sad_config() {
  StereoConfig c;
  c.matcher = StereoConfig::Matcher::Sad;
  return c;
}

// Smoothed noise: matchable everywhere, like a well-lit textured scene.
cv::Mat texture(cv::Size size, int seed) {
  cv::Mat noise(size, CV_8UC1);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(5, 5), 1.0);
  return noise;
}

// `img` moved right by dx px (linear interpolation): seen from the right
// image, a scene at disparity dx.
cv::Mat shifted(const cv::Mat& img, double dx) {
  cv::Mat out;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, 0);
  cv::warpAffine(img, out, m, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

std::vector<float> valid_values(const cv::Mat& disparity) {
  std::vector<float> v;
  for (int y = 0; y < disparity.rows; ++y)
    for (int x = 0; x < disparity.cols; ++x)
      if (const float d = disparity.at<float>(y, x); !std::isnan(d)) v.push_back(d);
  return v;
}

float median(std::vector<float> v) {
  if (v.empty()) return std::nanf("");
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Pixels where two disparity maps differ (NaN equals NaN).
int differences(const cv::Mat& a, const cv::Mat& b) {
  int n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const float u = a.at<float>(y, x), v = b.at<float>(y, x);
      if (std::isnan(u) != std::isnan(v) || (!std::isnan(u) && u != v)) ++n;
    }
  return n;
}

// Disparity back to StereoBM's x16 fixed point, `invalid` where NaN.
cv::Mat to_fixed16(const cv::Mat& disparity, std::int16_t invalid) {
  cv::Mat out(disparity.size(), CV_16SC1);
  for (int y = 0; y < disparity.rows; ++y)
    for (int x = 0; x < disparity.cols; ++x) {
      const float d = disparity.at<float>(y, x);
      out.at<std::int16_t>(y, x) = std::isnan(d) ? invalid : static_cast<std::int16_t>(std::lround(d * 16.f));
    }
  return out;
}

}  // namespace

TEST(StereoConfig, MatcherNamesRoundTrip) {
  for (auto m : {StereoConfig::Matcher::BlockMatching, StereoConfig::Matcher::SemiGlobal, StereoConfig::Matcher::Sad}) {
    StereoConfig::Matcher parsed = StereoConfig::Matcher::SemiGlobal;
    EXPECT_TRUE(matcher_from_string(to_string(m), parsed)) << to_string(m);
    EXPECT_EQ(parsed, m);
  }
  EXPECT_STREQ(to_string(StereoConfig::Matcher::Sad), "sad");
  StereoConfig::Matcher m = StereoConfig::Matcher::Sad;
  EXPECT_FALSE(matcher_from_string("SAD", m));
  EXPECT_FALSE(matcher_from_string("", m));
  EXPECT_EQ(m, StereoConfig::Matcher::Sad);
}

TEST(SadMatcher, RejectsBadSizes) {
  StereoConfig c = sad_config();
  c.block_size = 3;  // too small for StereoBM, fine for Sad
  EXPECT_TRUE(c.validate());
  c.block_size = 21;  // 21^2 * 62 = 27342 fits int16 window sums
  EXPECT_TRUE(c.validate());
  c.block_size = 23;  // 32798 does not
  EXPECT_FALSE(c.validate());
  c = sad_config();
  c.prefilter_cap = 63;
  c.block_size = 15;
  EXPECT_TRUE(c.validate());
  c.block_size = 17;
  EXPECT_FALSE(c.validate());
  c = sad_config();
  c.block_size = 10;
  EXPECT_FALSE(c.validate());
  c = sad_config();
  c.num_disparities = 24;
  EXPECT_FALSE(c.validate());

  StereoMatcher sm;
  const cv::Mat grey(240, 320, CV_8UC1, cv::Scalar(0));
  EXPECT_FALSE(sm.compute(grey, grey)) << "compute before init";
  // 80 disparities and a 9 px block need 88 columns for one full window.
  ASSERT_EQ(sad_config().num_disparities, 80);
  EXPECT_FALSE(sm.init(sad_config(), hal::StereoCalibration::ideal({87, 240}, 400, 0.12)));
  EXPECT_TRUE(sm.init(sad_config(), hal::StereoCalibration::ideal({88, 240}, 400, 0.12)));
  EXPECT_TRUE(sm.compute(cv::Mat(240, 88, CV_8UC1, cv::Scalar(0)), cv::Mat(240, 88, CV_8UC1, cv::Scalar(0))));
  EXPECT_FALSE(sm.init(sad_config(), hal::StereoCalibration::ideal({320, 6}, 400, 0.12)));
  ASSERT_TRUE(sm.init(sad_config(), hal::StereoCalibration::ideal({320, 240}, 400, 0.12)));
  EXPECT_TRUE(sm.compute(grey, grey));
  EXPECT_FALSE(sm.compute(grey(cv::Rect(0, 0, 100, 100)), grey));
  EXPECT_FALSE(sm.compute(grey, cv::Mat(240, 321, CV_8UC1, cv::Scalar(0))));
  EXPECT_FALSE(sm.compute(cv::Mat(240, 320, CV_16UC1, cv::Scalar(0)), grey));
  EXPECT_FALSE(sm.compute(cv::Mat(240, 320, CV_8UC4, cv::Scalar(0)), cv::Mat(240, 320, CV_8UC4)));
}

// The daemon's per-frame path must not allocate: not on the first frame after
// init, at either size, for either reference, BGR or grey.
TEST(SadMatcher, ComputeMakesNoHeapAllocation) {
  for (int width : {320, 640}) {
    test::SyntheticPair pair;
    const std::string err = test::render_default_pair(width, pair);
    ASSERT_TRUE(err.empty()) << err;
    cv::Mat grey_left, grey_right;
    cv::cvtColor(pair.frame.left, grey_left, cv::COLOR_BGR2GRAY);
    cv::cvtColor(pair.frame.right, grey_right, cv::COLOR_BGR2GRAY);
    for (auto ref : {Reference::Right, Reference::Left}) {
      StereoMatcher sm;
      ASSERT_TRUE(sm.init(sad_config(), pair.calib, ref));
      const realtime::AllocationScope scope;
      for (int i = 0; i < 3; ++i) {
        ASSERT_TRUE(sm.compute(pair.frame.left, pair.frame.right));
        ASSERT_TRUE(sm.compute(grey_left, grey_right));
      }
      EXPECT_EQ(scope.count(), 0u) << width << " px, reference " << (ref == Reference::Right ? "right" : "left");
      EXPECT_GT(sm.density(), 0.5);
      // The matcher's own BGR to grey (OpenCV's would allocate) is cvtColor's, bit for bit.
      const cv::Mat from_grey = sm.disparity().clone();
      ASSERT_TRUE(sm.compute(pair.frame.left, pair.frame.right));
      EXPECT_EQ(differences(sm.disparity(), from_grey), 0);
    }
  }
}

// A textured plane moved by a fractional disparity: the sub-pixel fit
// recovers the fraction, in both references and at a min_disparity offset.
TEST(SadMatcher, RecoversSubPixelDisparity) {
  const cv::Mat right = texture({320, 240}, 1);
  for (float d : {7.0f, 7.25f, 7.5f, 20.75f}) {
    const cv::Mat left = shifted(right, static_cast<double>(d));
    for (auto ref : {Reference::Right, Reference::Left}) {
      StereoConfig c = sad_config();
      if (d > 16) {
        c.min_disparity = 16;
        c.num_disparities = 16;
      }
      StereoMatcher sm;
      ASSERT_TRUE(sm.init(c, hal::StereoCalibration::ideal(right.size(), 400, 0.12), ref));
      ASSERT_TRUE(sm.compute(left, right));
      const std::vector<float> v = valid_values(sm.disparity());
      const auto close = std::count_if(v.begin(), v.end(), [&](float x) { return std::fabs(x - d) < 0.5f; });
      EXPECT_NEAR(median(v), d, 0.1f) << d;
      EXPECT_GT(static_cast<double>(close), 0.98 * static_cast<double>(v.size())) << d;
      EXPECT_GT(sm.density(), 0.6) << d;
    }
  }
}

// StereoBM leaves the last num_disparities columns of the right image
// unmatched, a quarter of the image at 320 px: the left image holds only part
// of their range. Sad matches them over the part it holds, as accurately as
// elsewhere, and a column whose part stops short of the true disparity finds
// no match rather than a wrong one.
TEST(SadMatcher, MatchesTheEdgeBandOverTheDisparitiesItHolds) {
  const cv::Mat right = texture({320, 240}, 3);
  const StereoConfig c = sad_config();
  const int r = c.block_size / 2, full = right.cols - 1 - r - (c.num_disparities - 1);
  for (float d : {7.25f, 30.5f}) {
    const cv::Mat left = shifted(right, static_cast<double>(d));
    StereoMatcher sm;
    ASSERT_TRUE(sm.init(c, hal::StereoCalibration::ideal(right.size(), 400, 0.12)));
    ASSERT_TRUE(sm.compute(left, right));
    // Columns that hold the true disparity with a margin, and those that do not.
    const int holds_last = right.cols - 1 - r - static_cast<int>(std::ceil(d)) - 2;
    int held = 0, held_close = 0, short_n = 0, short_matched = 0;
    for (int y = r; y < right.rows - r; ++y)
      for (int x = full + 1; x < right.cols; ++x) {
        const float m = sm.disparity().at<float>(y, x);
        if (x <= holds_last) {
          ++held;
          held_close += std::fabs(m - d) < 0.5f ? 1 : 0;            // NaN counts as not close
        } else if (x > right.cols - 1 - r - static_cast<int>(d)) {  // holds less than d
          ++short_n;
          short_matched += std::isnan(m) ? 0 : 1;
        }
      }
    std::printf("disparity %.2f: band columns that hold it matched within 0.5 px %.1f%%; beyond, matched %d of %d\n",
                static_cast<double>(d), 100.0 * held_close / held, short_matched, short_n);
    EXPECT_GT(held_close, held * 9 / 10) << d;
    EXPECT_LT(short_matched, short_n / 50 + 1) << d;
  }
}

// columns_seen() is where each matcher can match a given depth: every match
// of a plane at that depth lies inside, and most of the inside matches.
TEST(StereoMatcher, ColumnsSeenHoldEveryMatchAtTheirDepth) {
  const cv::Mat right = texture({320, 240}, 5);
  const auto calib = hal::StereoCalibration::ideal(right.size(), 400, 0.12);
  for (const float d : {7.25f, 30.5f}) {
    const cv::Mat left = shifted(right, static_cast<double>(d));
    for (auto matcher : {StereoConfig::Matcher::Sad, StereoConfig::Matcher::BlockMatching}) {
      StereoConfig c = sad_config();
      c.matcher = matcher;
      StereoMatcher sm;
      ASSERT_TRUE(sm.init(c, calib));
      ASSERT_TRUE(sm.compute(left, right));
      const cv::Range seen = sm.columns_seen(48.0 / static_cast<double>(d));
      int outside = 0, inside = 0, inside_matched = 0;
      for (int y = c.block_size; y < right.rows - c.block_size; ++y)
        for (int x = 0; x < right.cols; ++x) {
          const bool matched = !std::isnan(sm.disparity().at<float>(y, x));
          if (x < seen.start || x >= seen.end) outside += matched ? 1 : 0;
          else {
            ++inside;
            inside_matched += matched ? 1 : 0;
          }
        }
      EXPECT_EQ(outside, 0) << to_string(matcher) << " " << d;
      EXPECT_GT(inside_matched, inside * 95 / 100) << to_string(matcher) << " " << d;
      if (matcher == StereoConfig::Matcher::Sad)
        EXPECT_EQ(seen.end, right.cols - c.block_size / 2 - static_cast<int>(d) - 1) << d;
      else EXPECT_EQ(seen.end, right.cols - c.block_size / 2 - (c.num_disparities - 1)) << d;
    }
  }
}

// Flat windows fail the texture test; a period shorter than the search range
// fails the uniqueness test, unless uniqueness_ratio is 0. (The left-right
// check is off for the latter: its tie-break would reject the ties as well.)
TEST(SadMatcher, RejectsTexturelessAndAmbiguousWindows) {
  const auto calib = hal::StereoCalibration::ideal({320, 240}, 400, 0.12);
  StereoMatcher sm;
  ASSERT_TRUE(sm.init(sad_config(), calib));
  const cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(128));
  ASSERT_TRUE(sm.compute(flat, flat));
  EXPECT_EQ(sm.density(), 0.0);

  cv::Mat stripes(240, 320, CV_8UC1);
  for (int x = 0; x < stripes.cols; ++x)
    stripes.col(x).setTo(static_cast<int>(128 + 100 * std::sin(2 * CV_PI * x / 12.0)));
  const cv::Mat left = shifted(stripes, 5);
  StereoConfig c = sad_config();
  c.disp12_max_diff = -1;
  ASSERT_TRUE(sm.init(c, calib));
  ASSERT_TRUE(sm.compute(left, stripes));
  EXPECT_LT(sm.density(), 0.05);
  c.uniqueness_ratio = 0;
  ASSERT_TRUE(sm.init(c, calib));
  ASSERT_TRUE(sm.compute(left, stripes));
  EXPECT_GT(sm.density(), 0.5);
  EXPECT_NEAR(median(valid_values(sm.disparity())), 5.f, 0.1f) << "ties go to the smallest disparity";
}

// Rapport measures in the right image. Each left-reference match, carried to
// the right image, must find the same disparity there (where the right
// reference can search: not its last block_size/2 + 2 columns, which hold
// fewer than three disparities).
TEST(SadMatcher, RightAndLeftReferencesAgree) {
  test::SyntheticPair pair;
  const std::string err = test::render_default_pair(320, pair);
  ASSERT_TRUE(err.empty()) << err;
  StereoMatcher left_ref, right_ref;
  ASSERT_TRUE(left_ref.init(sad_config(), pair.calib, Reference::Left));
  ASSERT_TRUE(right_ref.init(sad_config(), pair.calib, Reference::Right));
  ASSERT_TRUE(left_ref.compute(pair.frame.left, pair.frame.right));
  ASSERT_TRUE(right_ref.compute(pair.frame.left, pair.frame.right));
  const cv::Mat& dl = left_ref.disparity();
  const cv::Mat& dr = right_ref.disparity();
  const StereoConfig c = sad_config();
  const int last_right_column = dl.cols - 1 - c.block_size / 2 - 2;
  int valid = 0, both = 0, agree = 0;
  for (int y = 0; y < dl.rows; ++y)
    for (int x = 0; x < dl.cols; ++x) {
      const float d = dl.at<float>(y, x);
      const int xr = static_cast<int>(std::lround(static_cast<float>(x) - d));
      if (std::isnan(d) || xr > last_right_column) continue;
      ++valid;
      if (xr < 0 || std::isnan(dr.at<float>(y, xr))) continue;
      ++both;
      if (std::fabs(dr.at<float>(y, xr) - d) <= 1.f) ++agree;
    }
  std::printf("left-reference matches also matched from the right: %.1f%%, agreeing within 1 px: %.1f%%\n",
              100.0 * both / valid, 100.0 * agree / both);
  EXPECT_GT(left_ref.density(), 0.5);
  EXPECT_NEAR(left_ref.density(), right_ref.density(), 0.05);
  EXPECT_GT(both, valid * 9 / 10);
  EXPECT_GT(agree, both * 97 / 100);

  // Left reference is, by construction, the right reference of the mirrored
  // pair with the roles swapped: the two must agree exactly.
  cv::Mat ml, mr;
  cv::flip(pair.frame.right, ml, 1);
  cv::flip(pair.frame.left, mr, 1);
  ASSERT_TRUE(right_ref.compute(ml, mr));
  cv::Mat mirrored;
  cv::flip(right_ref.disparity(), mirrored, 1);
  EXPECT_EQ(differences(dl, mirrored), 0);
}

// Each filter removes matches when on; the speckle filter leaves exactly what
// cv::filterSpeckles (the oracle) would keep, and nothing it would remove.
TEST(SadMatcher, HonoursEveryFilter) {
  test::SyntheticPair pair;
  const std::string err = test::render_default_pair(320, pair);
  ASSERT_TRUE(err.empty()) << err;
  const auto density_with = [&](auto change) {
    StereoConfig c = sad_config();
    change(c);
    StereoMatcher sm;
    EXPECT_TRUE(sm.init(c, pair.calib));
    EXPECT_TRUE(sm.compute(pair.frame.left, pair.frame.right));
    return sm.density();
  };
  const double all = density_with([](StereoConfig&) {});
  EXPECT_GT(density_with([](StereoConfig& c) { c.uniqueness_ratio = 0; }), all);
  EXPECT_GT(density_with([](StereoConfig& c) { c.disp12_max_diff = -1; }), all);
  EXPECT_GT(density_with([](StereoConfig& c) { c.speckle_window = 0; }), all);
  // The synthetic camera's noise alone passes the default texture threshold.
  EXPECT_LT(density_with([](StereoConfig& c) { c.texture_threshold = 1500; }), all);

  const std::int16_t invalid = -16;
  for (int window : {0, 100}) {
    StereoConfig c = sad_config();
    c.speckle_window = window;
    StereoMatcher sm;
    ASSERT_TRUE(sm.init(c, pair.calib));
    ASSERT_TRUE(sm.compute(pair.frame.left, pair.frame.right));
    const cv::Mat ours = to_fixed16(sm.disparity(), invalid);
    cv::Mat filtered = ours.clone();
    cv::filterSpeckles(filtered, invalid, 100, 2 * 16);
    const int changed = cv::countNonZero(filtered != ours);
    if (window == 0) EXPECT_GT(changed, 100) << "the frame has speckles to remove";
    else EXPECT_EQ(changed, 0);
  }
}
