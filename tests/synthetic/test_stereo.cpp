// The rendered pair is a correct rectified stereo pair: OpenCV's block matcher
// on (left, right) recovers the truth disparity d = fx * b / Z.
#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "synth_test_util.hpp"

namespace rapport::drivers::synthetic {
namespace {

using testing::parse_or_die;
using testing::render_frame;

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Block-matching disparity of the pair, in left-image pixels.
cv::Mat block_match(const hal::StereoFrame& f) {
  cv::Mat gl, gr, disp16, disp;
  cv::cvtColor(f.left, gl, cv::COLOR_BGR2GRAY);
  cv::cvtColor(f.right, gr, cv::COLOR_BGR2GRAY);
  auto bm = cv::StereoBM::create(64, 15);
  bm->compute(gl, gr, disp16);
  disp16.convertTo(disp, CV_32F, 1.0 / 16);
  return disp;
}

TEST(SyntheticStereo, BlockMatchingOnBackWallMatchesTruth) {
  for (double depth : {3.0, 5.0, 7.0}) {
    const Scenario sc = parse_or_die("[room]\nwidth_m = 6.0\ndepth_m = " + std::to_string(depth) + "\n");
    hal::StereoFrame f;
    render_frame(sc, f, 3);
    const cv::Mat disp = block_match(f);
    const double expected = 400.0 * 0.12 / depth;
    // The middle of the image is back wall in both views.
    std::vector<double> d;
    for (int v = 90; v < 150; ++v)
      for (int u = 110; u < 230; ++u)
        if (disp.at<float>(v, u) > 0) d.push_back(disp.at<float>(v, u));
    ASSERT_GT(d.size(), 5000u) << "matcher found no texture at " << depth << " m";
    EXPECT_NEAR(median(d), expected, 1.0) << "back wall at " << depth << " m";
    EXPECT_NEAR(median(d), expected, 0.25) << "back wall at " << depth << " m";
  }
}

TEST(SyntheticStereo, DisparityAtLeftPixelMatchesTruthDepthAtShiftedRightPixel) {
  // Whole default scene (walls, floor, furniture, people): truth is in the
  // right image, so the left pixel (xL, y) with disparity d maps to xR = xL - d.
  auto sc = default_scenario();
  ASSERT_TRUE(sc.is_ok()) << sc.message();
  hal::StereoFrame f;
  render_frame(sc.value(), f, 90);
  const cv::Mat disp = block_match(f);
  std::vector<double> err;
  int good = 0;
  for (int v = 8; v < 232; ++v)
    for (int u = 72; u < 312; ++u) {
      const float d = disp.at<float>(v, u);
      if (d <= 0) continue;
      const int xr = static_cast<int>(std::lround(u - d));
      if (xr < 0) continue;
      const float z = f.truth.depth_m.at<float>(v, xr);
      const double e = std::abs(static_cast<double>(d) - 400.0 * 0.12 / static_cast<double>(z));
      err.push_back(e);
      good += e < 1.0 ? 1 : 0;
    }
  ASSERT_GT(err.size(), 20000u);
  EXPECT_LT(median(err), 0.5);
  EXPECT_GT(static_cast<double>(good) / static_cast<double>(err.size()), 0.85);
}

TEST(SyntheticStereo, LeftCameraSeesNearObjectsFurtherRight) {
  // Disparity sign: a near box appears at larger x in the left image.
  const Scenario sc = parse_or_die(
      "[camera]\nnoise_sigma = 0.0\n[room]\nwall_color = [250, 250, 250]\ntexture_contrast = 0.0\n"
      "[[furniture]]\ncenter = [0.0, 1.6]\nsize = [0.4, 2.0, 0.2]\ncolor = [10, 10, 10]\n");
  hal::StereoFrame f;
  render_frame(sc, f);
  auto dark_centroid = [](const cv::Mat& bgr) {
    double sum = 0, n = 0;
    for (int u = 0; u < bgr.cols; ++u)
      if (bgr.at<cv::Vec3b>(100, u)[1] < 60) {
        sum += u;
        n += 1;
      }
    return sum / n;
  };
  const double shift = dark_centroid(f.left) - dark_centroid(f.right);
  EXPECT_NEAR(shift, 400.0 * 0.12 / 1.5, 0.6);  // front face at z = 1.5
}

}  // namespace
}  // namespace rapport::drivers::synthetic

namespace rapport::drivers::synthetic {
namespace {

TEST(SyntheticStereo, BlockMatchingAt640x480) {
  const Scenario sc = testing::parse_or_die("[camera]\nwidth = 640\nheight = 480\n[room]\ndepth_m = 5.0\n");
  hal::StereoFrame f;
  testing::render_frame(sc, f, 1);
  cv::Mat gl, gr, disp16;
  cv::cvtColor(f.left, gl, cv::COLOR_BGR2GRAY);
  cv::cvtColor(f.right, gr, cv::COLOR_BGR2GRAY);
  cv::StereoBM::create(64, 15)->compute(gl, gr, disp16);
  std::vector<double> d;
  for (int v = 180; v < 300; ++v)
    for (int u = 220; u < 460; ++u)
      if (disp16.at<short>(v, u) > 0) d.push_back(disp16.at<short>(v, u) / 16.0);
  ASSERT_GT(d.size(), 20000u);
  EXPECT_NEAR(median(d), 800.0 * 0.12 / 5.0, 0.25);  // focal scales with width
}

TEST(SyntheticLighting, GainScheduleScalesBrightness) {
  const Scenario sc = testing::parse_or_die(
      "[scenario]\nfps = 10.0\n[camera]\nnoise_sigma = 0.0\n[lighting]\ngain = [[0.0, 1.0], [1.0, 0.5]]\n");
  hal::StereoFrame a, b;
  testing::render_frame(sc, a, 0);
  testing::render_frame(sc, b, 10);
  const double ma = cv::mean(a.right)[1], mb = cv::mean(b.right)[1];
  EXPECT_NEAR(mb / ma, 0.5, 0.02);
  EXPECT_NEAR(cv::mean(b.left)[1] / cv::mean(a.left)[1], 0.5, 0.02);  // both views alike
}

}  // namespace
}  // namespace rapport::drivers::synthetic
