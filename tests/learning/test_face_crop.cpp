// The face crop: area resampling that agrees with OpenCV's INTER_AREA, the
// three normalisations, border handling, and no allocation per crop.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "rapport/perception/learning/face_crop.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace {

namespace lrn = rapport::perception::learning;

cv::Mat textured(int w, int h) {
  cv::Mat m(h, w, CV_8UC1);
  cv::randu(m, 0, 256);
  cv::GaussianBlur(m, m, {5, 5}, 1.5);
  return m;
}

lrn::FaceCropper cropper(lrn::Normalisation n, int source_width = 320) {
  lrn::FaceCropper c;
  lrn::CropSpec spec;
  spec.normalisation = n;
  EXPECT_TRUE(c.init(spec, source_width));
  return c;
}

TEST(FaceCrop, IntegerDownsamplingMatchesInterArea) {
  const cv::Mat img = textured(320, 240);
  auto c = cropper(lrn::Normalisation::None);
  std::vector<float> out(40 * 48);
  for (int factor : {1, 2, 3}) {
    const cv::Rect roi(37, 21, 40 * factor, 48 * factor);
    ASSERT_TRUE(c.crop(img, roi, out));
    cv::Mat ref;
    cv::resize(img(roi), ref, {40, 48}, 0, 0, cv::INTER_AREA);
    double worst = 0;
    for (int i = 0; i < 40 * 48; ++i)
      worst = std::max(worst, std::fabs(static_cast<double>(out[static_cast<std::size_t>(i)]) * 255.0 - ref.data[i]));
    EXPECT_LE(worst, 1.0) << "factor " << factor;
  }
}

TEST(FaceCrop, NonIntegerScalesStayCloseToInterArea) {
  const cv::Mat img = textured(320, 240);
  auto c = cropper(lrn::Normalisation::None);
  std::vector<float> out(40 * 48);
  // A 24 px face upsampled, a 130 px one downsampled by 3.25.
  for (cv::Rect2f roi : {cv::Rect2f(100.3f, 50.7f, 20.f, 24.f), cv::Rect2f(60.f, 30.f, 130.f, 156.f)}) {
    ASSERT_TRUE(c.crop(img, roi, out));
    cv::Mat ref;
    cv::resize(img(cv::Rect(roi)), ref, {40, 48}, 0, 0, roi.width < 40 ? cv::INTER_LINEAR : cv::INTER_AREA);
    double mean_err = 0;
    for (int i = 0; i < 40 * 48; ++i)
      mean_err += std::fabs(static_cast<double>(out[static_cast<std::size_t>(i)]) * 255.0 - ref.data[i]);
    EXPECT_LE(mean_err / (40 * 48), 4.0) << roi;
  }
}

TEST(FaceCrop, AnisotropicScaleAndShift) {
  const cv::Mat img = textured(320, 240);
  lrn::FaceCropper c;
  lrn::CropSpec spec;
  spec.normalisation = lrn::Normalisation::None;
  spec.scale_x = 2.f;
  spec.shift_y = 0.25f;
  ASSERT_TRUE(c.init(spec, 320));
  std::vector<float> out(40 * 48);
  // Face (100, 50, 40, 48): the crop spans x 80..160 and, a quarter of the
  // face lower, y 62..110.
  ASSERT_TRUE(c.crop(img, cv::Rect2f(100, 50, 40, 48), out));
  cv::Mat ref;
  cv::resize(img(cv::Rect(80, 62, 80, 48)), ref, {40, 48}, 0, 0, cv::INTER_AREA);
  double worst = 0;
  for (int i = 0; i < 40 * 48; ++i)
    worst = std::max(worst, std::fabs(static_cast<double>(out[static_cast<std::size_t>(i)]) * 255.0 - ref.data[i]));
  EXPECT_LE(worst, 1.0);
}

TEST(FaceCrop, Normalisations) {
  const cv::Mat img = textured(320, 240);
  std::vector<float> out(40 * 48);
  auto eq = cropper(lrn::Normalisation::Equalise);
  ASSERT_TRUE(eq.crop(img, cv::Rect2f(50, 40, 80, 96), out));
  cv::Mat ref;
  cv::equalizeHist(eq.last_crop(), ref);
  for (int i = 0; i < 40 * 48; ++i) ASSERT_FLOAT_EQ(out[static_cast<std::size_t>(i)], ref.data[i] / 255.f);
  auto st = cropper(lrn::Normalisation::Standardise);
  ASSERT_TRUE(st.crop(img, cv::Rect2f(50, 40, 80, 96), out));
  double mean = 0, sq = 0;
  for (float v : out) mean += static_cast<double>(v);
  mean /= static_cast<double>(out.size());
  for (float v : out) sq += (static_cast<double>(v) - mean) * (static_cast<double>(v) - mean);
  EXPECT_NEAR(mean, 0.0, 1e-5);
  // Divided by sd + 1 grey level: a little under unit variance.
  const double sd = std::sqrt(sq / static_cast<double>(out.size()));
  EXPECT_LT(sd, 1.0);
  EXPECT_GT(sd, 0.9);
  // A flat face has no contrast to standardise: zeros, not NaN.
  const cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(90));
  ASSERT_TRUE(st.crop(flat, cv::Rect2f(50, 40, 80, 96), out));
  for (float v : out) ASSERT_EQ(v, 0.f);
  auto none = cropper(lrn::Normalisation::None);
  ASSERT_TRUE(none.crop(flat, cv::Rect2f(50, 40, 80, 96), out));
  for (float v : out) ASSERT_FLOAT_EQ(v, 90.f / 255.f);
}

TEST(FaceCrop, BorderAndRejection) {
  const cv::Mat img = textured(320, 240);
  auto c = cropper(lrn::Normalisation::None);
  std::vector<float> out(40 * 48);
  // A third outside: cropped, the outside repeating the border column.
  ASSERT_TRUE(c.crop(img, cv::Rect2f(-20, 50, 60, 72), out));
  for (int v = 0; v < 48; ++v) EXPECT_EQ(c.last_crop().at<std::uint8_t>(v, 0), c.last_crop().at<std::uint8_t>(v, 1));
  // Mostly outside, empty, or too small a buffer: refused.
  EXPECT_FALSE(c.crop(img, cv::Rect2f(-50, 50, 60, 72), out));
  EXPECT_FALSE(c.crop(img, cv::Rect2f(300, 220, 60, 72), out));
  EXPECT_FALSE(c.crop(img, cv::Rect2f(10, 10, 0, 0), out));
  std::vector<float> small(10);
  EXPECT_FALSE(c.crop(img, cv::Rect2f(50, 50, 60, 72), small));
  EXPECT_FALSE(c.crop(cv::Mat(240, 320, CV_8UC3), cv::Rect2f(50, 50, 60, 72), out));
  lrn::CropSpec bad;
  bad.width = 2;
  EXPECT_FALSE(bad.validate());
  bad = {};
  bad.scale_y = 0.f;
  EXPECT_FALSE(bad.validate());
}

TEST(FaceCrop, NoAllocationPerCrop) {
  const cv::Mat img = textured(320, 240);
  for (auto n : {lrn::Normalisation::None, lrn::Normalisation::Equalise, lrn::Normalisation::Standardise}) {
    auto c = cropper(n);
    std::vector<float> out(40 * 48);
    rapport::realtime::AllocationScope scope;
    for (int i = 0; i < 50; ++i)
      ASSERT_TRUE(c.crop(img, cv::Rect2f(10.f + i, 20.f, 24.f + 2.f * i, 29.f + 2.f * i), out));
    EXPECT_EQ(scope.count(), 0u) << lrn::to_string(n);
  }
}

}  // namespace
