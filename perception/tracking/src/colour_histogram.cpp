#include <algorithm>
#include <cmath>
#include <type_traits>

#include "rapport/perception/tracking/colour_model.hpp"

namespace rapport::perception {

void ColourHistogram::reset(int bins) noexcept {
  count = std::clamp(bins, 0, kMaxBins);
  clear();
}

void ColourHistogram::clear() noexcept {
  bin.fill(0.f);
  total = 0.f;
}

void ColourHistogram::normalise() noexcept {
  if (empty()) return;
  const float k = 1.f / total;
  for (int u = 0; u < count; ++u) bin[static_cast<std::size_t>(u)] *= k;
  total = 1.f;
}

float ColourHistogram::bhattacharyya(const ColourHistogram& other) const noexcept {
  if (count != other.count || empty() || other.empty()) return 0.f;
  float s = 0.f;
  for (int u = 0; u < count; ++u) {
    const auto i = static_cast<std::size_t>(u);
    s += std::sqrt(bin[i] * other.bin[i]);
  }
  // Rounding can put identical distributions a few ulp above 1.
  return std::clamp(s / std::sqrt(total * other.total), 0.f, 1.f);
}

void ColourHistogram::blend(const ColourHistogram& observed, float alpha) noexcept {
  if (observed.empty() || observed.count != count) return;
  const float a = empty() ? 1.f : std::clamp(alpha, 0.f, 1.f);
  const float km = empty() ? 0.f : (1.f - a) / total, ko = a / observed.total;
  float sum = 0.f;
  for (int u = 0; u < count; ++u) {
    const auto i = static_cast<std::size_t>(u);
    bin[i] = km * bin[i] + ko * observed.bin[i];
    sum += bin[i];
  }
  total = sum;  // 1 up to rounding; kept exact so bhattacharyya stays consistent
}

float ColourHistogram::adapt(const ColourHistogram& observed) noexcept {
  const float alpha = empty() ? 1.f : 1.f - bhattacharyya(observed);
  blend(observed, alpha);
  return alpha;
}

namespace {

// Pixels of one colour sit side by side, so incrementing one histogram would
// chain every add on the previous one's store (a store-to-load round trip a
// pixel, longer with a float total). Two tallies taken in turn, integer
// unless weighted, halve the chain and the float total becomes a count; they
// are folded into h once per call (bench_colour times it).
template <typename T>
struct Tally {
  std::array<T, ColourHistogram::kMaxBins> t[2]{};
  T total = 0;
};

// One ellipse row, specialised on which tests apply so the common cases (no
// masks, or both) run without per-pixel branches on the options.
template <bool kLabels, bool kForeground, bool kKernel, typename T>
int accumulate_row(Tally<T>& tally, const std::uint8_t* bins, const std::uint8_t* labels, std::uint8_t self,
                   const std::uint8_t* fg, int x0, int x1, int stride, float cx, float inv_a2, float row_w) noexcept {
  int n = 0;
  for (int x = x0; x < x1; x += stride) {
    if constexpr (kLabels) {
      const std::uint8_t l = labels[x];
      if (l != 0 && l != self) continue;
    }
    if constexpr (kForeground) {
      if (!fg[x]) continue;
    }
    if constexpr (kKernel) {
      const float dx = static_cast<float>(x) - cx;
      const float w = std::max(0.f, row_w - dx * dx * inv_a2);
      tally.t[n & 1][bins[x]] += w;
      tally.total += w;
    } else {
      ++tally.t[n & 1][bins[x]];
    }
    ++n;
  }
  return n;
}

template <bool kLabels, bool kForeground, bool kKernel>
int accumulate_spans(ColourHistogram& h, const cv::Mat& bins, const Ellipse& e, const cv::Mat* labels,
                     std::uint8_t self, const cv::Mat* fg, int stride) noexcept {
  if (!(e.half_axes.width > 0.f) || !(e.half_axes.height > 0.f)) return 0;  // EllipseSpans' empty case
  const float inv_a2 = 1.f / (e.half_axes.width * e.half_axes.width);
  const float inv_b2 = 1.f / (e.half_axes.height * e.half_axes.height);
  using T = std::conditional_t<kKernel, float, std::uint32_t>;
  Tally<T> tally;
  int n = 0;
  for (Span s : EllipseSpans(e, bins.size(), stride)) {
    const int x0 = (s.x0 + stride - 1) / stride * stride;  // first grid column in the span
    const float dy = static_cast<float>(s.y) - e.centre.y;
    n += accumulate_row<kLabels, kForeground, kKernel>(tally, bins.ptr<std::uint8_t>(s.y),
                                                       kLabels ? labels->ptr<std::uint8_t>(s.y) : nullptr, self,
                                                       kForeground ? fg->ptr<std::uint8_t>(s.y) : nullptr, x0, s.x1,
                                                       stride, e.centre.x, inv_a2, 1.f - dy * dy * inv_b2);
  }
  if (n == 0) return 0;
  for (std::size_t u = 0; u < h.bin.size(); ++u) h.bin[u] += static_cast<float>(tally.t[0][u] + tally.t[1][u]);
  h.total += kKernel ? static_cast<float>(tally.total) : static_cast<float>(n);
  return n;
}

using SpansFn = int (*)(ColourHistogram&, const cv::Mat&, const Ellipse&, const cv::Mat*, std::uint8_t, const cv::Mat*,
                        int) noexcept;

template <bool kKernel>
SpansFn pick(bool labels, bool fg) noexcept {
  if (labels) return fg ? accumulate_spans<true, true, kKernel> : accumulate_spans<true, false, kKernel>;
  return fg ? accumulate_spans<false, true, kKernel> : accumulate_spans<false, false, kKernel>;
}

bool matches(const cv::Mat* m, const cv::Mat& bins) noexcept {
  return m == nullptr || (m->type() == CV_8UC1 && m->size() == bins.size());
}

}  // namespace

int accumulate(ColourHistogram& h, const cv::Mat& bins, const Ellipse& e, const cv::Mat* labels,
               std::uint8_t self_label, const cv::Mat* foreground, const AccumulateOptions& options) noexcept {
  if (bins.type() != CV_8UC1 || !matches(labels, bins) || !matches(foreground, bins)) return -1;
  const int stride = std::max(1, options.stride);
  const SpansFn fn = options.kernel ? pick<true>(labels != nullptr, foreground != nullptr)
                                    : pick<false>(labels != nullptr, foreground != nullptr);
  return fn(h, bins, e, labels, self_label, foreground, stride);
}

}  // namespace rapport::perception
