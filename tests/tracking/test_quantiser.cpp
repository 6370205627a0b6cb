// The HSV bin image against cv::cvtColor(COLOR_BGR2HSV) + the same binning,
// and the value-range exclusion of thesis Sec. 2.2.2.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "rapport/perception/tracking/colour_model.hpp"
#include "tracking_frames.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

// The peer route: OpenCV's HSV, then HsvBinning::from_hsv per pixel.
cv::Mat reference_bins(const cv::Mat& bgr, const HsvBinning& binning) {
  cv::Mat hsv, out(bgr.size(), CV_8UC1);
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  for (int y = 0; y < hsv.rows; ++y)
    for (int x = 0; x < hsv.cols; ++x) {
      const cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
      out.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(binning.from_hsv(p[0], p[1], p[2]));
    }
  return out;
}

double agreement(const cv::Mat& a, const cv::Mat& b) {
  return 1.0 - static_cast<double>(cv::countNonZero(a != b)) / static_cast<double>(a.total());
}

// What a plain 32^3 table of cell-centre bins would give: the design the
// quantiser's full table replaces.
double plain_lut_agreement(const cv::Mat& bgr, const cv::Mat& reference, const HsvBinning& binning) {
  std::size_t same = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b& p = bgr.at<cv::Vec3b>(y, x);
      const int c = binning.from_bgr((p[0] & ~7) + 4, (p[1] & ~7) + 4, (p[2] & ~7) + 4);
      same += c == reference.at<std::uint8_t>(y, x);
    }
  return static_cast<double>(same) / static_cast<double>(bgr.total());
}

void expect_agreement(const cv::Mat& bgr, const char* what) {
  HsvQuantiser q;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(q.init(bgr.size(), HsvBins{}));
  const double init_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(q.quantise(bgr));
  const cv::Mat ref = reference_bins(bgr, q.binning());
  const double ours = agreement(q.bins(), ref), plain = plain_lut_agreement(bgr, ref, q.binning());
  std::printf("%s %dx%d: quantiser agrees with cvtColor+binning on %.4f%% of pixels "
              "(a plain 32^3 cell-centre table: %.2f%%); init %.0f ms\n",
              what, bgr.cols, bgr.rows, 100 * ours, 100 * plain, init_ms);
  // Identical by construction (the table replicates cvtColor's fixed-point
  // arithmetic); >= 99% is the contract should a future OpenCV round differently.
  EXPECT_GE(ours, 0.99);
  EXPECT_EQ(ours, 1.0) << "differs from OpenCV's HSV rounding";
}

}  // namespace

TEST(HsvBins, ValidatesLayoutAndRanges) {
  EXPECT_TRUE(HsvBins{}.validate());
  EXPECT_EQ(HsvBins{}.size(), 68);
  HsvBins b;
  b.n_h = 0;
  EXPECT_FALSE(b.validate());
  b = {};
  b.n_h = 16;
  b.n_s = 16;
  b.n_v = 1;
  EXPECT_FALSE(b.validate()) << "257 bins exceed the histogram";
  b.n_v = 0;
  EXPECT_FALSE(b.validate());
  b = {};
  b.v_min = 0.9f;
  b.v_max = 0.5f;
  EXPECT_FALSE(b.validate());
  b = {};
  b.s_min = 1.f;
  EXPECT_FALSE(b.validate());
  HsvQuantiser q;
  EXPECT_FALSE(q.init({0, 10}, HsvBins{}));
}

TEST(HsvQuantiser, AgreesWithCvtColorOnRandomImages) {
  cv::Mat bgr(240, 320, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
  expect_agreement(bgr, "random");
}

TEST(HsvQuantiser, AgreesWithCvtColorOnEveryColour) {
  cv::Mat all(4096, 4096, CV_8UC3);
  for (int i = 0; i < 1 << 24; ++i)
    all.at<cv::Vec3b>(i >> 12, i & 4095) = {static_cast<std::uint8_t>(i >> 16), static_cast<std::uint8_t>(i >> 8),
                                            static_cast<std::uint8_t>(i)};
  expect_agreement(all, "all 2^24 colours");
}

TEST(HsvQuantiser, AgreesWithCvtColorOnSyntheticFrames) {
  for (int width : {320, 640}) {
    const test::TrackingFrame w = test::render_tracking_frame(std::string(drivers::synthetic::default_scenario_toml()),
                                                              width, 40);
    ASSERT_TRUE(w.error.empty()) << w.error;
    expect_agreement(w.frame.right, "synthetic default scenario");
  }
}

TEST(HsvQuantiser, RejectsWrongSizeOrType) {
  HsvQuantiser q;
  ASSERT_TRUE(q.init({32, 24}, HsvBins{}));
  EXPECT_FALSE(q.quantise(cv::Mat(24, 32, CV_8UC1, cv::Scalar(0))));
  EXPECT_FALSE(q.quantise(cv::Mat(24, 31, CV_8UC3, cv::Scalar(0))));
  EXPECT_TRUE(q.quantise(cv::Mat(24, 32, CV_8UC3, cv::Scalar(0, 0, 200))));
  EXPECT_EQ(q.bins().type(), CV_8UC1);
  EXPECT_EQ(q.bins().at<std::uint8_t>(5, 5), 7) << "red, saturated: hue bin 0, saturation bin 7";
}

TEST(HsvBinning, UnreliableChromaGoesToValueBins) {
  HsvBinning b;
  const HsvBins layout;
  ASSERT_TRUE(b.init(layout));
  const int n_hs = layout.n_h * layout.n_s;
  auto value_bin = [&](int v) { return n_hs + std::min(v * layout.n_v / 256, layout.n_v - 1); };
  // Black, white, grey and near-greys: value bins by brightness.
  EXPECT_EQ(b.from_bgr(0, 0, 0), n_hs);
  EXPECT_EQ(b.from_bgr(255, 255, 255), n_hs + layout.n_v - 1);
  EXPECT_EQ(b.from_bgr(128, 128, 128), value_bin(128));
  EXPECT_EQ(b.from_bgr(120, 128, 135), value_bin(135)) << "S = 0.11 < s_min";
  // Saturated but too dark (V = 20/255 < v_min) or clipped (V = 250/255 > v_max).
  EXPECT_EQ(b.from_bgr(0, 0, 20), n_hs);
  EXPECT_EQ(b.from_bgr(0, 0, 250), value_bin(250));
  // Saturated colours of moderate brightness: (h, s) bins. H in degrees:
  // red 0, yellow 60, green 120, cyan 180, blue 240, magenta 300.
  auto hs = [&](int hue_deg, int s_bin) { return hue_deg * layout.n_h / 360 * layout.n_s + s_bin; };
  EXPECT_EQ(b.from_bgr(0, 0, 200), hs(0, 7));
  EXPECT_EQ(b.from_bgr(0, 200, 200), hs(60, 7));
  EXPECT_EQ(b.from_bgr(0, 200, 0), hs(120, 7));
  EXPECT_EQ(b.from_bgr(200, 200, 0), hs(180, 7));
  EXPECT_EQ(b.from_bgr(200, 0, 0), hs(240, 7));
  EXPECT_EQ(b.from_bgr(200, 0, 200), hs(300, 7));
  // Half saturation: S = 100/200 -> bin floor((0.5 - 0.12) / 0.88 * 8) = 3.
  EXPECT_EQ(b.from_bgr(100, 100, 200), hs(0, 3));
  for (int v = 0; v < 256; v += 5) EXPECT_GE(b.from_bgr(v, v, v), n_hs) << v;
}
