// Stereo unpacking and frame-id widening: pure functions, no camera.
#include <vector>

#include <gtest/gtest.h>

#include "rapport/drivers/camera/aravis/aravis_source.hpp"
#include "rapport/drivers/camera/aravis/stereo_unpack.hpp"

namespace rapport::drivers {
namespace {

using Layout = AravisOptions::Layout;

TEST(FrameIdUnwrapper, WidensAcrossTheSixteenBitWrap) {
  FrameIdUnwrapper u;
  std::uint64_t missed = 99;
  EXPECT_EQ(u.next(65533, missed), 65533u);
  EXPECT_EQ(missed, 0u);
  EXPECT_EQ(u.next(65534, missed), 65534u);
  EXPECT_EQ(u.next(65535, missed), 65535u);
  EXPECT_EQ(u.next(1, missed), 65536u) << "block id 0 is never used";
  EXPECT_EQ(missed, 0u);
  EXPECT_EQ(u.next(4, missed), 65539u);
  EXPECT_EQ(missed, 2u);
}

TEST(FrameIdUnwrapper, CountsMissedIdsAcrossTheWrap) {
  FrameIdUnwrapper u;
  std::uint64_t missed = 0;
  u.next(65534, missed);
  EXPECT_EQ(u.next(2, missed), 65537u);  // 65535 and 1 never arrived
  EXPECT_EQ(missed, 2u);
}

TEST(FrameIdUnwrapper, RestartedCameraStillIncreases) {
  FrameIdUnwrapper u;
  std::uint64_t missed = 0;
  u.next(500, missed);
  EXPECT_EQ(u.next(3, missed), 501u);
  EXPECT_EQ(missed, 0u);
  EXPECT_EQ(u.next(3, missed), 502u);
  EXPECT_EQ(u.next(1'000'000, missed), 502u + 999'997u) << "64-bit extended ids";
}

TEST(StereoUnpack, ParsesGenicamNames) {
  PixelCode c{};
  EXPECT_TRUE(parse_pixel_code("Mono8", c));
  EXPECT_EQ(c, PixelCode::Mono8);
  EXPECT_TRUE(parse_pixel_code("BayerGR8", c));
  EXPECT_EQ(c, PixelCode::BayerGR8);
  EXPECT_TRUE(is_bayer(c));
  EXPECT_FALSE(parse_pixel_code("Mono16", c));
  EXPECT_FALSE(parse_pixel_code("", c));
  EXPECT_EQ(stereo_region({320, 240}, Layout::SideBySide), cv::Size(640, 240));
  EXPECT_EQ(stereo_region({320, 240}, Layout::RowInterleaved), cv::Size(320, 480));
}

// raw(x, y) = (x + 3y) % 256, so every source pixel is identifiable.
std::vector<unsigned char> ramp(cv::Size region, int channels) {
  std::vector<unsigned char> raw(static_cast<std::size_t>(region.area() * channels));
  for (int y = 0; y < region.height; ++y)
    for (int x = 0; x < region.width; ++x)
      for (int c = 0; c < channels; ++c)
        raw[static_cast<std::size_t>((y * region.width + x) * channels + c)] =
            static_cast<unsigned char>((x + 3 * y + 50 * c) % 256);
  return raw;
}

TEST(StereoUnpack, SideBySideMono) {
  const cv::Size eye{40, 10};
  const auto raw = ramp(stereo_region(eye, Layout::SideBySide), 1);
  cv::Mat left, right;
  unpack_stereo(raw.data(), eye, Layout::SideBySide, PixelCode::Mono8, left, right);
  ASSERT_EQ(left.size(), eye);
  ASSERT_EQ(left.type(), CV_8UC3);
  for (int y = 0; y < eye.height; ++y) {
    for (int x = 0; x < eye.width; ++x) {
      EXPECT_EQ(left.at<cv::Vec3b>(y, x), cv::Vec3b::all(static_cast<uchar>((x + 3 * y) % 256)));
      EXPECT_EQ(right.at<cv::Vec3b>(y, x), cv::Vec3b::all(static_cast<uchar>((x + eye.width + 3 * y) % 256)));
    }
  }
}

TEST(StereoUnpack, RowInterleavedMono) {
  const cv::Size eye{16, 8};
  const auto raw = ramp(stereo_region(eye, Layout::RowInterleaved), 1);
  cv::Mat left, right;
  unpack_stereo(raw.data(), eye, Layout::RowInterleaved, PixelCode::Mono8, left, right);
  for (int y = 0; y < eye.height; ++y) {
    for (int x = 0; x < eye.width; ++x) {
      EXPECT_EQ(left.at<cv::Vec3b>(y, x)[0], (x + 3 * (2 * y)) % 256);
      EXPECT_EQ(right.at<cv::Vec3b>(y, x)[0], (x + 3 * (2 * y + 1)) % 256);
    }
  }
}

TEST(StereoUnpack, RgbBecomesBgrAndPreallocatedBuffersStay) {
  const cv::Size eye{8, 4};
  const auto raw = ramp(stereo_region(eye, Layout::SideBySide), 3);
  cv::Mat left(eye, CV_8UC3), right(eye, CV_8UC3);
  const uchar* l = left.data;
  unpack_stereo(raw.data(), eye, Layout::SideBySide, PixelCode::RGB8, left, right);
  EXPECT_EQ(left.data, l);
  const cv::Vec3b px = right.at<cv::Vec3b>(1, 2);  // source pixel (10, 1): R, G, B = 13, 63, 113
  EXPECT_EQ(px, cv::Vec3b(113, 63, 13));
  unpack_stereo(raw.data(), eye, Layout::SideBySide, PixelCode::BGR8, left, right);
  EXPECT_EQ(right.at<cv::Vec3b>(1, 2), cv::Vec3b(13, 63, 113));
}

TEST(StereoUnpack, BayerRggbRedSceneIsRed) {
  const cv::Size eye{16, 8};
  const cv::Size region = stereo_region(eye, Layout::SideBySide);
  // RGGB tiles seeing pure red: R sites 200, G and B sites 0.
  std::vector<unsigned char> raw(static_cast<std::size_t>(region.area()), 0);
  for (int y = 0; y < region.height; y += 2)
    for (int x = 0; x < region.width; x += 2) raw[static_cast<std::size_t>(y * region.width + x)] = 200;
  cv::Mat left, right;
  unpack_stereo(raw.data(), eye, Layout::SideBySide, PixelCode::BayerRG8, left, right);
  for (const cv::Mat* m : {&left, &right}) {
    const cv::Vec3b c = m->at<cv::Vec3b>(4, 6);  // interior pixel
    EXPECT_EQ(c[2], 200) << "red";
    EXPECT_EQ(c[0], 0) << "blue";
    EXPECT_EQ(c[1], 0) << "green";
  }
}

}  // namespace
}  // namespace rapport::drivers
