// Bit-exact INTER_LINEAR_EXACT resampling of 8-bit images, and integrals.
#include "pyramid.hpp"

#include <algorithm>
#include <cmath>

namespace rapport::perception::faces {

void ResizeAxis::build(int source, int destination) {
  src_size = source;
  dst_size = destination;
  ofs.assign(static_cast<std::size_t>(destination), 0);
  c0.assign(static_cast<std::size_t>(destination), 0);
  c1.assign(static_cast<std::size_t>(destination), 0);
  lo = 0;
  hi = destination;
  // OpenCV derives the step as 1 / (dst / src) in IEEE double (softdouble);
  // src / dst directly can differ in the last bit and move a tap.
  const double inv_scale = static_cast<double>(destination) / static_cast<double>(source);
  const double scale = 1.0 / inv_scale;
  for (int i = 0; i < destination; ++i) {
    const double f = scale * (static_cast<double>(i) + 0.5) - 0.5;
    const int fi = static_cast<int>(std::floor(f));
    if (fi >= 0 && source > 1) {
      if (fi < source - 1) {
        const auto k = static_cast<std::size_t>(i);
        ofs[k] = fi;
        // Round half to even, as OpenCV's cvRound(softdouble).
        const auto w1 = static_cast<std::uint16_t>(std::nearbyint((f - fi) * 256.0));
        c1[k] = w1;
        c0[k] = static_cast<std::uint16_t>(w1 >= 256 ? 0 : 256 - w1);
      } else {
        hi = std::min(hi, i);
      }
    } else {
      lo = std::max(lo, i + 1);
    }
  }
}

namespace {

// One output row's horizontal pass, columns [x0, x1), 8 fractional bits.
void hline(const std::uint8_t* s, const ResizeAxis& ax, int x0, int x1, std::uint16_t* out) noexcept {
  const auto first = static_cast<std::uint16_t>(s[0] << 8);
  const auto last = static_cast<std::uint16_t>(s[ax.src_size - 1] << 8);
  const int a = std::clamp(ax.lo, x0, x1), b = std::clamp(ax.hi, a, x1);
  int i = x0;
  for (; i < a; ++i) *out++ = first;
  const int* o = ax.ofs.data();
  const std::uint16_t* w0 = ax.c0.data();
  const std::uint16_t* w1 = ax.c1.data();
  for (; i < b; ++i) {
    const std::uint8_t* p = s + o[i];
    *out++ = static_cast<std::uint16_t>(w0[i] * p[0] + w1[i] * p[1]);
  }
  for (; i < x1; ++i) *out++ = last;
}

}  // namespace

void resize_roi(const cv::Mat& src, const ResizeAxis& ax, const ResizeAxis& ay, const cv::Rect& roi, std::uint8_t* dst,
                std::size_t dst_step, std::uint16_t* lines) noexcept {
  const int w = roi.width;
  std::uint16_t* buf[2] = {lines, lines + w};
  int tag[2] = {-1, -1};
  // Consecutive output rows share source rows (always when upscaling), so a
  // two-row cache halves the horizontal work.
  auto fetch = [&](int row, int keep) -> const std::uint16_t* {
    for (int k = 0; k < 2; ++k)
      if (tag[k] == row) return buf[k];
    const int k = tag[0] == keep ? 1 : 0;
    hline(src.ptr<std::uint8_t>(row), ax, roi.x, roi.x + w, buf[k]);
    tag[k] = row;
    return buf[k];
  };
  for (int y = roi.y; y < roi.y + roi.height; ++y, dst += dst_step) {
    if (y < ay.lo || y >= ay.hi) {
      const std::uint16_t* h = fetch(y < ay.lo ? 0 : ay.src_size - 1, -2);
      for (int x = 0; x < w; ++x) dst[x] = static_cast<std::uint8_t>((h[x] + 128u) >> 8);
      continue;
    }
    const auto k = static_cast<std::size_t>(y);
    const int iy = ay.ofs[k];
    const std::uint16_t* h0 = fetch(iy, -2);
    const std::uint16_t* h1 = fetch(iy + 1, iy);
    const std::uint32_t c0 = ay.c0[k], c1 = ay.c1[k];
    for (int x = 0; x < w; ++x) {
      const std::uint32_t v = (h0[x] * c0 + h1[x] * c1 + (1u << 15)) >> 16;
      dst[x] = static_cast<std::uint8_t>(std::min(v, 255u));
    }
  }
}

void integral(const std::uint8_t* src, std::size_t src_step, int w, int h, std::int32_t* sum, std::uint32_t* sqsum,
              int stride) noexcept {
  std::fill(sum, sum + w + 1, 0);
  std::fill(sqsum, sqsum + w + 1, 0u);
  for (int y = 0; y < h; ++y, src += src_step) {
    const std::int32_t* s0 = sum + static_cast<std::ptrdiff_t>(y) * stride;
    const std::uint32_t* q0 = sqsum + static_cast<std::ptrdiff_t>(y) * stride;
    std::int32_t* s1 = sum + static_cast<std::ptrdiff_t>(y + 1) * stride;
    std::uint32_t* q1 = sqsum + static_cast<std::ptrdiff_t>(y + 1) * stride;
    s1[0] = 0;
    q1[0] = 0;
    std::int32_t rs = 0;
    std::uint32_t rq = 0;
    for (int x = 0; x < w; ++x) {
      const std::uint32_t v = src[x];
      rs += static_cast<std::int32_t>(v);
      rq += v * v;
      s1[x + 1] = s0[x + 1] + rs;
      q1[x + 1] = q0[x + 1] + rq;
    }
  }
}

}  // namespace rapport::perception::faces
