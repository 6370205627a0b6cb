#include <algorithm>
#include <cmath>
#include <string>

#include "rapport/perception/tracking/colour_model.hpp"

namespace rapport::perception {

namespace {

// cv::cvtColor(COLOR_BGR2HSV)'s fixed-point reciprocals (color_hsv.simd.hpp):
// S = round(255 diff / V), H = round(30 h' / diff), 12 fractional bits,
// tables rounded with cvRound (lrint).
constexpr int kHsvShift = 12;

struct HsvTables {
  std::array<int, 256> sdiv{}, hdiv{};
  HsvTables() {
    for (int i = 1; i < 256; ++i) {
      sdiv[static_cast<std::size_t>(i)] = static_cast<int>(std::lrint((255 << kHsvShift) / (1. * i)));
      hdiv[static_cast<std::size_t>(i)] = static_cast<int>(std::lrint((180 << kHsvShift) / (6. * i)));
    }
  }
};
const HsvTables& hsv_tables() {
  static const HsvTables t;
  return t;
}

}  // namespace

Status HsvBins::validate() const {
  if (n_h < 1 || n_s < 1 || n_v < 1) return Status::error("HsvBins: n_h, n_s, n_v must be >= 1");
  if (n_h > ColourHistogram::kMaxBins || n_s > ColourHistogram::kMaxBins || size() > ColourHistogram::kMaxBins)
    return Status::error("HsvBins: n_h * n_s + n_v must be <= " + std::to_string(ColourHistogram::kMaxBins));
  if (!(v_min >= 0.f) || !(v_max <= 1.f) || !(v_min < v_max))
    return Status::error("HsvBins: need 0 <= v_min < v_max <= 1");
  if (!(s_min >= 0.f) || !(s_min < 1.f)) return Status::error("HsvBins: need 0 <= s_min < 1");
  return Status::ok();
}

Status HsvBinning::init(const HsvBins& bins) {
  if (Status s = bins.validate(); !s) return s;
  bins_ = bins;
  const int n_hs = bins.n_h * bins.n_s;
  // Every threshold is decided once here, in float on the 8-bit level, so the
  // per-pixel tests are integer lookups and cannot disagree with themselves.
  s_lo_ = 256;
  for (int i = 0; i < 256; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const float f = static_cast<float>(i) / 255.f;
    chroma_ok_[u] = f >= bins.v_min && f <= bins.v_max;
    const int vb = std::min(static_cast<int>(f * static_cast<float>(bins.n_v)), bins.n_v - 1);
    value_bin_[u] = static_cast<std::uint8_t>(n_hs + vb);
    if (f >= bins.s_min && s_lo_ == 256) s_lo_ = i;
    const float sf = std::max(0.f, (f - bins.s_min) / (1.f - bins.s_min));
    sat_bin_[u] = static_cast<std::uint8_t>(std::min(static_cast<int>(sf * static_cast<float>(bins.n_s)),
                                                     bins.n_s - 1));
    // H is 0..179 (degrees / 2); 180 and above cannot come from cvtColor but
    // wrap to red rather than index past the last hue bin.
    const int h = i % 180;
    hue_bin_[u] = static_cast<std::uint8_t>(std::min(h * bins.n_h / 180, bins.n_h - 1) * bins.n_s);
  }
  return Status::ok();
}

int HsvBinning::from_bgr(int b, int g, int r) const noexcept {
  const HsvTables& t = hsv_tables();
  const int v = std::max({b, g, r});
  const int diff = v - std::min({b, g, r});
  const int s = (diff * t.sdiv[static_cast<std::size_t>(v)] + (1 << (kHsvShift - 1))) >> kHsvShift;
  // OpenCV's tie order: R as maximum first, then G, then B.
  int h = v == r ? g - b : v == g ? b - r + 2 * diff : r - g + 4 * diff;
  h = (h * t.hdiv[static_cast<std::size_t>(diff)] + (1 << (kHsvShift - 1))) >> kHsvShift;
  if (h < 0) h += 180;
  return from_hsv(h, s, v);
}

Status HsvQuantiser::init(cv::Size size, const HsvBins& bins) {
  if (size.width <= 0 || size.height <= 0) return Status::error("HsvQuantiser: empty image size");
  if (Status s = binning_.init(bins); !s) return s;
  lut_.resize(std::size_t{1} << 24);
  std::uint8_t* out = lut_.data();
  for (int b = 0; b < 256; ++b)
    for (int g = 0; g < 256; ++g)
      for (int r = 0; r < 256; ++r) *out++ = static_cast<std::uint8_t>(binning_.from_bgr(b, g, r));
  bins_.create(size, CV_8UC1);
  bins_.setTo(0);
  return Status::ok();
}

bool HsvQuantiser::quantise(const cv::Mat& bgr) noexcept {
  if (bgr.type() != CV_8UC3 || bgr.size() != bins_.size() || lut_.empty()) return false;
  const std::uint8_t* lut = lut_.data();
  for (int y = 0; y < bgr.rows; ++y) {
    const std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    std::uint8_t* out = bins_.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, p += 3) out[x] = lut[std::size_t{p[0]} << 16 | std::size_t{p[1]} << 8 | p[2]];
  }
  return true;
}

}  // namespace rapport::perception
