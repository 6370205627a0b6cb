#include "rapport/drivers/camera/dc1394/raw_stereo.hpp"

#include <array>

#include <opencv2/imgproc.hpp>

namespace rapport::drivers {

namespace {

struct TileName {
  BayerTile tile;
  std::string_view name;
};
constexpr std::array<TileName, 5> kTiles{{{BayerTile::Mono, "YYYY"},
                                          {BayerTile::RGGB, "RGGB"},
                                          {BayerTile::GRBG, "GRBG"},
                                          {BayerTile::GBRG, "GBRG"},
                                          {BayerTile::BGGR, "BGGR"}}};

constexpr std::array<std::string_view, 2> kDemosaicNames{"bilinear", "edge_aware"};

// OpenCV's RGGB-style aliases name the tile as BayerTile does.
int bgr_code(BayerTile tile, Demosaic d) noexcept {
  static constexpr int kCodes[4][2] = {
      {cv::COLOR_BayerRGGB2BGR, cv::COLOR_BayerRGGB2BGR_EA},
      {cv::COLOR_BayerGRBG2BGR, cv::COLOR_BayerGRBG2BGR_EA},
      {cv::COLOR_BayerGBRG2BGR, cv::COLOR_BayerGBRG2BGR_EA},
      {cv::COLOR_BayerBGGR2BGR, cv::COLOR_BayerBGGR2BGR_EA},
  };
  if (tile == BayerTile::Mono) return cv::COLOR_GRAY2BGR;
  return kCodes[static_cast<int>(tile) - 1][static_cast<int>(d)];
}

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace

const char* to_string(BayerTile t) noexcept { return kTiles[static_cast<std::size_t>(t)].name.data(); }

bool parse_bayer_tile(std::string_view name, BayerTile& out) noexcept {
  for (const TileName& t : kTiles) {
    if (t.name == name) {
      out = t.tile;
      return true;
    }
  }
  return false;
}

bool bayer_tile_from_register(std::uint32_t value, BayerTile& out) noexcept {
  const char text[4] = {static_cast<char>(value >> 24), static_cast<char>(value >> 16), static_cast<char>(value >> 8),
                        static_cast<char>(value)};
  return parse_bayer_tile(std::string_view(text, 4), out);
}

const char* to_string(Demosaic d) noexcept { return kDemosaicNames[static_cast<std::size_t>(d)].data(); }

bool parse_demosaic(std::string_view name, Demosaic& out) noexcept {
  for (std::size_t i = 0; i < kDemosaicNames.size(); ++i) {
    if (kDemosaicNames[i] == name) {
      out = static_cast<Demosaic>(i);
      return true;
    }
  }
  return false;
}

Status RawStereo::check_sizes(cv::Size sensor, cv::Size out, BayerTile tile) {
  if (sensor.width <= 0 || sensor.height <= 0) return Status::error("sensor size must be positive");
  if (out != sensor && out != cv::Size(sensor.width / 2, sensor.height / 2))
    return Status::error("frames of " + size_text(out) + " cannot be made from a " + size_text(sensor) +
                         " sensor (its size or half of it)");
  // A tile only repeats on even sizes (and OpenCV's Bayer conversions need
  // at least 3 rows and columns); halving takes 2x2 blocks.
  if ((tile != BayerTile::Mono || out != sensor) &&
      (sensor.width % 2 != 0 || sensor.height % 2 != 0 || sensor.width < 4 || sensor.height < 4))
    return Status::error("a Bayer or halved sensor needs an even size of at least 4x4, not " + size_text(sensor));
  return Status::ok();
}

Status RawStereo::init(cv::Size sensor, cv::Size out, BayerTile tile, Demosaic demosaic) {
  if (Status s = check_sizes(sensor, out, tile); !s) return s;
  sensor_ = sensor;
  out_ = out;
  tile_ = tile;
  code_ = bgr_code(tile, demosaic);
  for (int i = 0; i < 2; ++i) {
    planes_[i].create(sensor, CV_8UC1);
    if (out != sensor) bgr_[i].create(sensor, CV_8UC3);
  }
  return Status::ok();
}

void RawStereo::to_bgr(const cv::Mat& raw, cv::Mat& bgr_sensor, cv::Mat& out) {
  out.create(out_, CV_8UC3);
  if (out_ == sensor_) {
    cv::cvtColor(raw, out, code_);
    return;
  }
  cv::cvtColor(raw, bgr_sensor, code_);
  halve_area(bgr_sensor, out);
}

void halve_area(const cv::Mat& src, cv::Mat& dst) {
  CV_Assert(src.type() == CV_8UC3 && src.cols % 2 == 0 && src.rows % 2 == 0);
  dst.create(src.rows / 2, src.cols / 2, CV_8UC3);
  for (int y = 0; y < dst.rows; ++y) {
    const std::uint8_t* a = src.ptr<std::uint8_t>(2 * y);
    const std::uint8_t* b = src.ptr<std::uint8_t>(2 * y + 1);
    std::uint8_t* o = dst.ptr<std::uint8_t>(y);
    for (int x = 0; x < dst.cols; ++x, a += 6, b += 6, o += 3) {
      // OpenCV's rounding for a 2x2 area: (sum + 2) / 4.
      for (int c = 0; c < 3; ++c) o[c] = static_cast<std::uint8_t>((a[c] + a[c + 3] + b[c] + b[c + 3] + 2) >> 2);
    }
  }
}

void RawStereo::convert_interleaved(const std::uint8_t* data, std::size_t stride, int left_byte, cv::Mat& left,
                                    cv::Mat& right) {
  // A header on the camera's buffer (only read): two channels per pixel.
  const cv::Mat both(sensor_, CV_8UC2, const_cast<std::uint8_t*>(data), stride);
  cv::split(both, planes_);
  const cv::Mat& l = planes_[left_byte == 0 ? 0 : 1];
  const cv::Mat& r = planes_[left_byte == 0 ? 1 : 0];
  to_bgr(l, bgr_[0], left);
  to_bgr(r, bgr_[1], right);
}

void RawStereo::convert_planes(const std::uint8_t* left_data, const std::uint8_t* right_data, std::size_t stride,
                               cv::Mat& left, cv::Mat& right) {
  const cv::Mat l(sensor_, CV_8UC1, const_cast<std::uint8_t*>(left_data), stride);
  const cv::Mat r(sensor_, CV_8UC1, const_cast<std::uint8_t*>(right_data), stride);
  to_bgr(l, bgr_[0], left);
  to_bgr(r, bgr_[1], right);
}

void mosaic(const cv::Mat& bgr, BayerTile tile, cv::Mat& raw) {
  CV_Assert(bgr.type() == CV_8UC3);
  if (tile == BayerTile::Mono) {
    cv::cvtColor(bgr, raw, cv::COLOR_BGR2GRAY);
    return;
  }
  raw.create(bgr.size(), CV_8UC1);
  // The channel (B 0, G 1, R 2) at each place of the tile, row by row.
  const std::string_view name = to_string(tile);
  int channel[4];
  for (int i = 0; i < 4; ++i)
    channel[i] = name[static_cast<std::size_t>(i)] == 'B' ? 0 : name[static_cast<std::size_t>(i)] == 'G' ? 1 : 2;
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* in = bgr.ptr<cv::Vec3b>(y);
    auto* o = raw.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x) o[x] = in[x][channel[(y % 2) * 2 + x % 2]];
  }
}

void interleave(const cv::Mat& left_raw, const cv::Mat& right_raw, int left_byte, cv::Mat& interleaved) {
  CV_Assert(left_raw.type() == CV_8UC1 && right_raw.type() == CV_8UC1 && left_raw.size() == right_raw.size());
  const cv::Mat planes[2] = {left_byte == 0 ? left_raw : right_raw, left_byte == 0 ? right_raw : left_raw};
  cv::merge(planes, 2, interleaved);
}

}  // namespace rapport::drivers
