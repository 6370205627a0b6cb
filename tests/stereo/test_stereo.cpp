#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "middlebury.hpp"
#include "rapport/perception/stereo/stereo.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "synthetic_pair.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

StereoConfig config_for(StereoConfig::Matcher m) {
  StereoConfig c;
  c.matcher = m;
  if (m == StereoConfig::Matcher::SemiGlobal) c.block_size = 5;
  return c;
}

const char* name(StereoConfig::Matcher m) {
  switch (m) {
    case StereoConfig::Matcher::BlockMatching: return "StereoBM";
    case StereoConfig::Matcher::SemiGlobal: return "StereoSGBM";
    case StereoConfig::Matcher::Sad: return "Sad";
  }
  return "?";
}

constexpr StereoConfig::Matcher kMatchers[] = {StereoConfig::Matcher::BlockMatching, StereoConfig::Matcher::SemiGlobal,
                                               StereoConfig::Matcher::Sad};

}  // namespace

TEST(StereoConfig, RejectsBadParameters) {
  StereoConfig c;
  c.num_disparities = 40;
  EXPECT_FALSE(c.validate());
  c = {};
  c.block_size = 8;
  EXPECT_FALSE(c.validate());
  c = {};
  EXPECT_TRUE(c.validate());
}

// Bad-pixel rates (error > 1 px and > 2 px, unmatched counted as bad) on the
// four classic Middlebury pairs, for every matcher. Printed for the record;
// the bounds catch a broken matcher set-up (wrong scale, wrong reference),
// and our Sad must be as accurate and as dense as StereoBM, whose method it is.
TEST(Stereo, MiddleburyBadPixelRates) {
  auto pairs = test::load_middlebury(test::shared_dir() + "/data/stereo/middlebury");
  if (pairs.empty()) GTEST_SKIP() << "../shared/data/stereo/middlebury not present";
  std::map<std::pair<StereoConfig::Matcher, std::string>, DisparityScore> scores;
  std::printf("%-8s %-11s %7s %7s %9s %9s %8s\n", "pair", "matcher", "bad1", "bad2", "bad1(m)", "bad2(m)", "density");
  for (auto m : kMatchers) {
    for (const auto& p : pairs) {
      StereoMatcher sm;
      auto calib = hal::StereoCalibration::ideal(p.left.size(), 400.0, 0.12);
      ASSERT_TRUE(sm.init(config_for(m), calib, Reference::Left));
      ASSERT_TRUE(sm.compute(p.left, p.right));
      const DisparityScore s = score_disparity(sm.disparity(), p.truth, 0);
      std::printf("%-8s %-11s %6.1f%% %6.1f%% %8.1f%% %8.1f%% %7.1f%%\n", p.name.c_str(), name(m), 100 * s.bad1,
                  100 * s.bad2, 100 * s.bad1_matched, 100 * s.bad2_matched, 100 * s.density);
      EXPECT_GT(s.density, 0.5) << p.name;
      EXPECT_LT(s.bad2_matched, 0.25) << p.name << " " << name(m);
      scores[{m, p.name}] = s;
    }
  }
  for (const auto& p : pairs) {
    const DisparityScore& bm = scores[{StereoConfig::Matcher::BlockMatching, p.name}];
    const DisparityScore& sad = scores[{StereoConfig::Matcher::Sad, p.name}];
    EXPECT_LT(sad.bad2_matched, bm.bad2_matched + 0.01) << p.name;
    EXPECT_GT(sad.density, bm.density - 0.03) << p.name;
  }
}

// On the synthetic world, depth from the right-reference disparity matches the
// rendered truth, and unmatched pixels are NaN, never 0.
TEST(Stereo, SyntheticDepthMatchesTruthInTheReferenceImage) {
  test::SyntheticPair pair;
  const std::string err = test::render_default_pair(320, pair);
  ASSERT_TRUE(err.empty()) << err;
  const hal::StereoFrame& f = pair.frame;

  for (auto m : kMatchers) {
    StereoMatcher sm;
    ASSERT_TRUE(sm.init(config_for(m), pair.calib, Reference::Right));
    ASSERT_TRUE(sm.compute(f.left, f.right));
    std::vector<float> rel;
    int zeros = 0;
    for (int y = 0; y < f.right.rows; ++y)
      for (int x = 0; x < f.right.cols; ++x) {
        const float z = sm.depth().at<float>(y, x);
        const float t = f.truth.depth_m.at<float>(y, x);
        if (z == 0.f) ++zeros;
        if (std::isnan(z) || !(t > 0.f)) continue;
        rel.push_back(std::fabs(z - t) / t);
      }
    ASSERT_FALSE(rel.empty());
    std::nth_element(rel.begin(), rel.begin() + static_cast<long>(rel.size() / 2), rel.end());
    const float median = rel[rel.size() / 2];
    std::printf("%s: density %.1f%%, median relative depth error %.2f%%\n", name(m), 100 * sm.density(),
                100.0 * static_cast<double>(median));
    EXPECT_EQ(zeros, 0);
    EXPECT_GT(sm.density(), 0.5);
    EXPECT_LT(median, m == StereoConfig::Matcher::Sad ? 0.015 : 0.03) << name(m);
  }
}

TEST(Stereo, ComputeReusesItsBuffers) {
  cv::Mat left(240, 320, CV_8UC3), right(240, 320, CV_8UC3);
  cv::randu(left, 0, 255);
  right = left.clone();
  StereoMatcher sm;
  ASSERT_TRUE(sm.init(config_for(StereoConfig::Matcher::BlockMatching),
                      hal::StereoCalibration::ideal({320, 240}, 400, 0.12)));
  ASSERT_TRUE(sm.compute(left, right));
  const void* d = sm.disparity().data;
  const void* z = sm.depth().data;
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(sm.compute(left, right));
  EXPECT_EQ(sm.disparity().data, d);
  EXPECT_EQ(sm.depth().data, z);
  // Heap use inside OpenCV's matcher, per frame after warm-up: reported, since
  // OpenCV's parallel backend may allocate task state.
  const auto before = realtime::thread_allocations();
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(sm.compute(left, right));
  std::printf("StereoBM: %.1f allocations per frame (OpenCV internals)\n",
              static_cast<double>(realtime::thread_allocations() - before) / 10.0);
  EXPECT_FALSE(sm.compute(left(cv::Rect(0, 0, 100, 100)), right));
}
