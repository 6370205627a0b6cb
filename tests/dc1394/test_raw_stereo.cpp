// The Bumblebee2's raw frame to a BGR pair: tiles, bytes, demosaicing.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "rapport/drivers/camera/dc1394/raw_stereo.hpp"

namespace rapport::drivers {
namespace {

// Smooth colour gradients: what demosaicing reconstructs well.
cv::Mat gradient(cv::Size size, int phase) {
  cv::Mat bgr(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>((x + phase) % 200 + 20), static_cast<uchar>(y % 180 + 40),
                                          static_cast<uchar>((x + y + 3 * phase) % 150 + 60));
  cv::GaussianBlur(bgr, bgr, cv::Size(7, 7), 0);
  return bgr;
}

double mean_error(const cv::Mat& a, const cv::Mat& b, int border = 2) {
  const cv::Rect inner(border, border, a.cols - 2 * border, a.rows - 2 * border);
  const cv::Scalar m = cv::mean(cv::abs(cv::Mat(a, inner) - cv::Mat(b, inner)));
  return (m[0] + m[1] + m[2]) / 3.0;
}

TEST(RawStereo, TheBayerTileRegisterReadsFourLetters) {
  BayerTile t{};
  ASSERT_TRUE(bayer_tile_from_register(0x52474742, t));  // "RGGB"
  EXPECT_EQ(t, BayerTile::RGGB);
  ASSERT_TRUE(bayer_tile_from_register(0x47524247, t));  // "GRBG"
  EXPECT_EQ(t, BayerTile::GRBG);
  ASSERT_TRUE(bayer_tile_from_register(0x59595959, t));  // "YYYY": mono
  EXPECT_EQ(t, BayerTile::Mono);
  EXPECT_FALSE(bayer_tile_from_register(0x00000000, t));
  EXPECT_FALSE(bayer_tile_from_register(0x42475247, t));  // "BGRG": no tile
  EXPECT_FALSE(bayer_tile_from_register(0x72676762, t));  // "rggb"
  EXPECT_TRUE(parse_bayer_tile("BGGR", t));
  EXPECT_EQ(t, BayerTile::BGGR);
  EXPECT_FALSE(parse_bayer_tile("rggb", t));
  EXPECT_STREQ(to_string(BayerTile::GBRG), "GBRG");
}

// Mosaic with a tile, demosaic with the same tile: the gradient comes back
// within a few levels. With the tile read wrongly red and blue swap, and
// the error is tens of levels: the mapping to OpenCV's codes is what this
// checks.
TEST(RawStereo, EachTileDemosaicsBackAndAWrongTileDoesNot) {
  const cv::Size size(64, 48);
  const cv::Mat bgr = gradient(size, 0);
  for (BayerTile tile : {BayerTile::RGGB, BayerTile::GRBG, BayerTile::GBRG, BayerTile::BGGR}) {
    cv::Mat raw;
    mosaic(bgr, tile, raw);
    cv::Mat l, r;
    RawStereo right_tile;
    ASSERT_TRUE(right_tile.init(size, size, tile, Demosaic::Bilinear));
    right_tile.convert_planes(raw.data, raw.data, raw.step, l, r);
    EXPECT_LT(mean_error(l, bgr), 3.0) << to_string(tile);
    const BayerTile wrong = tile == BayerTile::RGGB ? BayerTile::BGGR : BayerTile::RGGB;
    RawStereo wrong_tile;
    ASSERT_TRUE(wrong_tile.init(size, size, wrong, Demosaic::Bilinear));
    wrong_tile.convert_planes(raw.data, raw.data, raw.step, l, r);
    EXPECT_GT(mean_error(l, bgr), 10.0) << to_string(tile) << " read as " << to_string(wrong);
  }
}

// Format7 mode 3: one byte per sensor in each 16-bit pixel. Grey planes go
// through exactly; left_byte picks which byte is the left image.
TEST(RawStereo, InterleavedBytesSplitIntoTheEyesLeftBytePicks) {
  const cv::Size size(40, 30);
  cv::Mat a(size, CV_8UC1), b(size, CV_8UC1);
  cv::randu(a, 0, 256);
  cv::randu(b, 0, 256);
  for (int left_byte : {0, 1}) {
    cv::Mat both;
    interleave(a, b, left_byte, both);
    ASSERT_EQ(both.type(), CV_8UC2);
    EXPECT_EQ(both.at<cv::Vec2b>(3, 5)[left_byte], a.at<uchar>(3, 5));
    RawStereo raw;
    ASSERT_TRUE(raw.init(size, size, BayerTile::Mono, Demosaic::Bilinear));
    cv::Mat l, r;
    raw.convert_interleaved(both.data, both.step, left_byte, l, r);
    cv::Mat lg, rg;
    cv::cvtColor(l, lg, cv::COLOR_BGR2GRAY);
    cv::cvtColor(r, rg, cv::COLOR_BGR2GRAY);
    EXPECT_EQ(cv::norm(lg, a, cv::NORM_INF), 0.0) << "left_byte " << left_byte;
    EXPECT_EQ(cv::norm(rg, b, cv::NORM_INF), 0.0) << "left_byte " << left_byte;
  }
}

TEST(RawStereo, SmallerFramesAreAreaAveragedAndBadSizesRefused) {
  const cv::Size sensor(64, 48), out(32, 24);
  const cv::Mat bgr = gradient(sensor, 5);
  cv::Mat raw;
  mosaic(bgr, BayerTile::GBRG, raw);
  RawStereo conv;
  ASSERT_TRUE(conv.init(sensor, out, BayerTile::GBRG, Demosaic::EdgeAware));
  cv::Mat l, r;
  conv.convert_planes(raw.data, raw.data, raw.step, l, r);
  ASSERT_EQ(l.size(), out);
  cv::Mat expected;
  cv::resize(bgr, expected, out, 0, 0, cv::INTER_AREA);
  EXPECT_LT(mean_error(l, expected, 1), 3.0);

  RawStereo bad;
  EXPECT_FALSE(bad.init(sensor, cv::Size(80, 48), BayerTile::RGGB, Demosaic::Bilinear));
  EXPECT_FALSE(bad.init(sensor, cv::Size(48, 36), BayerTile::RGGB, Demosaic::Bilinear));
  EXPECT_FALSE(bad.init(cv::Size(63, 48), cv::Size(63, 48), BayerTile::RGGB, Demosaic::Bilinear));
  EXPECT_TRUE(bad.init(cv::Size(63, 48), cv::Size(63, 48), BayerTile::Mono, Demosaic::Bilinear));
}

// Our allocation-free 2x2 area average is OpenCV's INTER_AREA to the bit
// (bench_dc1394 times the two side by side).
TEST(RawStereo, HalvingIsOpenCvsAreaResizeExactly) {
  for (const cv::Size size : {cv::Size(640, 480), cv::Size(66, 34), cv::Size(2, 2)}) {
    cv::Mat src(size, CV_8UC3);
    cv::randu(src, 0, 256);
    cv::Mat ours, theirs;
    halve_area(src, ours);
    cv::resize(src, theirs, cv::Size(size.width / 2, size.height / 2), 0, 0, cv::INTER_AREA);
    ASSERT_EQ(ours.size(), theirs.size());
    EXPECT_EQ(cv::norm(ours, theirs, cv::NORM_INF), 0.0) << size;
  }
}

}  // namespace
}  // namespace rapport::drivers
