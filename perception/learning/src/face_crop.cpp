#include "rapport/perception/learning/face_crop.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace rapport::perception::learning {

namespace {

// The source pixels [a, b) of output cell i of n over [lo, lo + len); a
// cell narrower than one pixel widens to one, so that upsampling
// interpolates linearly instead of repeating pixels.
void cell(float lo, float len, int i, int n, float& a, float& b) noexcept {
  const float step = len / static_cast<float>(n);
  a = lo + step * static_cast<float>(i);
  b = a + step;
  if (step < 1.f) {
    const float c = 0.5f * (a + b);
    a = c - 0.5f;
    b = c + 0.5f;
  }
}

int clampi(int v, int hi) noexcept { return v < 0 ? 0 : (v > hi ? hi : v); }

}  // namespace

const char* to_string(Normalisation n) noexcept {
  switch (n) {
    case Normalisation::None: return "none";
    case Normalisation::Equalise: return "equalise";
    case Normalisation::Standardise: return "standardise";
  }
  return "?";
}

bool parse_normalisation(std::string_view s, Normalisation& out) noexcept {
  for (Normalisation n : {Normalisation::None, Normalisation::Equalise, Normalisation::Standardise})
    if (s == to_string(n)) {
      out = n;
      return true;
    }
  return false;
}

Status CropSpec::validate() const {
  if (width < 8 || width > 256 || height < 8 || height > 256)
    return Status::error("crop: width and height must be in [8, 256] pixels");
  if (!(scale_x >= 0.5f && scale_x <= 3.f) || !(scale_y >= 0.5f && scale_y <= 3.f))
    return Status::error("crop: scale_x and scale_y must be in [0.5, 3]");
  if (!(shift_y >= -1.f && shift_y <= 1.f)) return Status::error("crop: shift_y must be in [-1, 1] face heights");
  return Status::ok();
}

Status FaceCropper::init(const CropSpec& spec, int max_source_width) {
  if (Status s = spec.validate(); !s) return s;
  if (max_source_width < 1) return Status::error("crop: no source width");
  spec_ = spec;
  crop8_.create(spec.height, spec.width, CV_8UC1);
  equalised_.create(spec.height, spec.width, CV_8UC1);
  row_acc_.assign(static_cast<std::size_t>(max_source_width) * 3 + 4, 0.f);
  return Status::ok();
}

bool FaceCropper::crop(const cv::Mat& gray, cv::Rect2f face, std::span<float> out, float min_inside) noexcept {
  const int w = spec_.width, h = spec_.height;
  if (gray.empty() || gray.type() != CV_8UC1 || out.size() < static_cast<std::size_t>(w * h)) return false;
  if (!(face.width >= 2.f && face.height >= 2.f)) return false;
  const float cx = face.x + 0.5f * face.width, cy = face.y + (0.5f + spec_.shift_y) * face.height;
  const float rw = face.width * spec_.scale_x, rh = face.height * spec_.scale_y;
  const float x0 = cx - 0.5f * rw, y0 = cy - 0.5f * rh;
  // Too much outside the image: the crop would be mostly repeated border.
  const float ix = std::max(0.f, std::min(x0 + rw, static_cast<float>(gray.cols)) - std::max(x0, 0.f));
  const float iy = std::max(0.f, std::min(y0 + rh, static_cast<float>(gray.rows)) - std::max(y0, 0.f));
  if (ix * iy < min_inside * rw * rh) return false;
  const int first_col = static_cast<int>(std::floor(x0 - 1.f));
  const int cols = static_cast<int>(std::ceil(x0 + rw + 1.f)) - first_col;
  if (cols > static_cast<int>(row_acc_.size())) return false;
  const int max_x = gray.cols - 1, max_y = gray.rows - 1;
  for (int v = 0; v < h; ++v) {
    float ya = 0, yb = 0;
    cell(y0, rh, v, h, ya, yb);
    // Vertical pass: each source column's coverage-weighted sum over [ya, yb).
    std::fill(row_acc_.begin(), row_acc_.begin() + cols, 0.f);
    for (int y = static_cast<int>(std::floor(ya)); static_cast<float>(y) < yb; ++y) {
      const float wy = std::min(yb, static_cast<float>(y + 1)) - std::max(ya, static_cast<float>(y));
      if (wy <= 0.f) continue;
      const std::uint8_t* row = gray.ptr<std::uint8_t>(clampi(y, max_y));
      for (int c = 0; c < cols; ++c) row_acc_[static_cast<std::size_t>(c)] += wy * row[clampi(first_col + c, max_x)];
    }
    std::uint8_t* dst = crop8_.ptr<std::uint8_t>(v);
    for (int u = 0; u < w; ++u) {
      float xa = 0, xb = 0;
      cell(x0, rw, u, w, xa, xb);
      float sum = 0.f;
      for (int x = static_cast<int>(std::floor(xa)); static_cast<float>(x) < xb; ++x) {
        const float wx = std::min(xb, static_cast<float>(x + 1)) - std::max(xa, static_cast<float>(x));
        if (wx > 0.f) sum += wx * row_acc_[static_cast<std::size_t>(clampi(x - first_col, cols - 1))];
      }
      const float area = (xb - xa) * (yb - ya);
      dst[u] = cv::saturate_cast<std::uint8_t>(sum / area);
    }
  }
  const cv::Mat* src = &crop8_;
  if (spec_.normalisation == Normalisation::Equalise) {
    cv::equalizeHist(crop8_, equalised_);
    src = &equalised_;
  }
  const std::size_t n = static_cast<std::size_t>(w * h);
  const std::uint8_t* p = src->ptr<std::uint8_t>(0);  // continuous: created whole
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(p[i]) / 255.f;
  if (spec_.normalisation == Normalisation::Standardise) {
    double mean = 0, sq = 0;
    for (std::size_t i = 0; i < n; ++i) mean += static_cast<double>(out[i]);
    mean /= static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i)
      sq += (static_cast<double>(out[i]) - mean) * (static_cast<double>(out[i]) - mean);
    const double sd = std::sqrt(sq / static_cast<double>(n));
    const auto inv = static_cast<float>(1.0 / (sd + 1.0 / 255.0));
    const auto m = static_cast<float>(mean);
    for (std::size_t i = 0; i < n; ++i) out[i] = (out[i] - m) * inv;
  }
  return true;
}

}  // namespace rapport::perception::learning
