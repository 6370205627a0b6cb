#include "sad_matcher.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/asan_interface.h>
#endif

namespace rapport::perception::detail {

namespace {

using Cost = std::int16_t;
constexpr Cost kMaxCost = std::numeric_limits<Cost>::max();
// Disparities handled per inner loop: a compile-time trip count (and
// num_disparities a multiple of it) lets GCC's -O2 "very cheap" vectoriser
// replace the loop whole, with no scalar epilogue or alias versioning.
constexpr int kLanes = 16;

// Under ASan+UBSan a check on every byte keeps GCC from vectorising the
// per-disparity kernels, and the sanitizer suite spent most of its time in
// them (perf over rapport-eval detect). So those kernels run uninstrumented, and
// their callers check, once per row, that every region the kernels index is
// addressable: an overrun is still reported, against the whole region.
#if defined(__SANITIZE_ADDRESS__)
#define RAPPORT_KERNEL __attribute__((no_sanitize("address", "undefined")))
void require_addressable(const void* p, std::size_t bytes) noexcept {
  if (void* bad = __asan_region_is_poisoned(const_cast<void*>(p), bytes)) {
    __asan_describe_address(bad);
    std::abort();
  }
}
#else
#define RAPPORT_KERNEL
inline void require_addressable(const void*, std::size_t) noexcept {}
#endif

// Blocks of 16 outputs; the last block is moved back to end at w - 1 and
// overlaps the one before (recomputing a pure function), so there is no
// scalar tail. Needs w >= 18, which init() guarantees.
void xsobel_row(const std::uint8_t* __restrict r0, const std::uint8_t* __restrict r1, const std::uint8_t* __restrict r2,
                std::uint8_t* __restrict out, int w, int cap) noexcept {
  out[0] = out[w - 1] = static_cast<std::uint8_t>(cap);
  for (int x0 = 1;; x0 += kLanes) {
    x0 = std::min(x0, w - 1 - kLanes);
    for (int k = 0; k < kLanes; ++k) {
      const int x = x0 + k;
      const int g = (r0[x + 1] - r0[x - 1]) + 2 * (r1[x + 1] - r1[x - 1]) + (r2[x + 1] - r2[x - 1]);
      out[x] = static_cast<std::uint8_t>(std::clamp(g, -cap, cap) + cap);
    }
    if (x0 == w - 1 - kLanes) break;
  }
}

// x-Sobel clipped to [-cap, cap] and offset by cap (StereoBM's XSOBEL): SAD on
// gradients is blind to the gain and offset differences between the cameras.
// Rows reflect at the top and bottom; the first and last columns are flat.
void prefilter_xsobel(const cv::Mat& src, int cap, std::uint8_t* dst) noexcept {
  const int w = src.cols, h = src.rows;
  for (int y = 0; y < h; ++y)
    xsobel_row(src.ptr<std::uint8_t>(y > 0 ? y - 1 : std::min(1, h - 1)), src.ptr<std::uint8_t>(y),
               src.ptr<std::uint8_t>(y < h - 1 ? y + 1 : std::max(h - 2, 0)), dst + static_cast<std::ptrdiff_t>(y) * w,
               w, cap);
}

const cv::Mat& mirror_into(const cv::Mat& src, cv::Mat& dst) noexcept {
  for (int y = 0; y < src.rows; ++y) {
    const std::uint8_t* s = src.ptr<std::uint8_t>(y);
    std::uint8_t* d = dst.ptr<std::uint8_t>(y);
    std::reverse_copy(s, s + src.cols, d);
  }
  return dst;
}

// |a - b| as (max - a) | (max - b), one of the two being 0: four SSE2 byte
// operations, where max - min makes GCC add a compare-and-blend.
RAPPORT_KERNEL inline std::uint8_t absdiff(std::uint8_t a, std::uint8_t b) noexcept {
  const std::uint8_t m = a > b ? a : b;
  return static_cast<std::uint8_t>((m - a) | (m - b));
}

// A column sum moved down one row: the entering row's cost in, the leaving
// row's out. Sums wrap modulo 2^16 in between but end in range (the
// block_size and prefilter_cap limit of StereoConfig::validate).
RAPPORT_KERNEL inline Cost moved(Cost sum, std::uint8_t a_in, std::uint8_t b_in, std::uint8_t a_out,
                                 std::uint8_t b_out) noexcept {
  return static_cast<Cost>(sum + absdiff(a_in, b_in) - absdiff(a_out, b_out));
}

// The entering row of one column, for every disparity.
RAPPORT_KERNEL void move_column(Cost* __restrict col, std::uint8_t a_in, const std::uint8_t* __restrict b_in,
                                std::uint8_t a_out, const std::uint8_t* __restrict b_out, int ndisp) noexcept {
  for (int d0 = 0; d0 < ndisp; d0 += kLanes)
    for (int k = 0; k < kLanes; ++k) {
      const int d = d0 + k;
      col[d] = moved(col[d], a_in, b_in[d], a_out, b_out[d]);
    }
}

// Per lane k, over the disparities d = k (mod 16): the smallest window sum,
// its first d, and the second smallest. The winner's neighbours d +- 1 lie
// in other lanes, and no two disparities of one lane are neighbours, which
// is what lets pick() find the runner-up without a second pass.
struct Lanes {
  Cost min[kLanes];
  Cost arg[kLanes];
  Cost second[kLanes];
};

// Lane 0 = the minimum of the lanes, by halves (one vector operation each).
template <int H>
RAPPORT_KERNEL inline void fold_min(Cost* m) noexcept {
  for (int k = 0; k < H; ++k) {
    const Cost m0 = m[k], m1 = m[k + H];
    m[k] = m1 < m0 ? m1 : m0;
  }
}

RAPPORT_KERNEL inline Cost min_of(Cost* m) noexcept {
  fold_min<8>(m);
  fold_min<4>(m);
  fold_min<2>(m);
  fold_min<1>(m);
  return m[0];
}

// One step along the row for one reference pixel, all disparities at once:
// brings the entering column down to this row, slides the window sum, keeps
// the lanes, and folds the sums into the running minima of the target pixels
// they pair with (the other diagonal of the cost volume, which the left-right
// check needs). Operands are loaded unconditionally and compared as values,
// so the selects if-convert (conditional loads or std::min's references keep
// GCC's loop scalar). An argmin is kept as the max of "improved ? key : 0"
// with a key that grows along the scan: the last improvement is the argmin.
RAPPORT_KERNEL void slide(Cost* __restrict col_in, const Cost* __restrict col_out, Cost* __restrict window,
                          Cost* __restrict target_min, Cost* __restrict target_key, const Cost* __restrict iota,
                          const Cost* __restrict down, std::uint8_t a_in, const std::uint8_t* __restrict b_in,
                          std::uint8_t a_out, const std::uint8_t* __restrict b_out, int ndisp, Lanes& lanes) noexcept {
  for (int k = 0; k < kLanes; ++k) {  // not std::fill: an instrumented call under ASan
    lanes.min[k] = lanes.second[k] = kMaxCost;
    lanes.arg[k] = 0;
  }
  for (int d0 = 0; d0 < ndisp; d0 += kLanes)
    for (int k = 0; k < kLanes; ++k) {
      const int d = d0 + k;
      const Cost c = moved(col_in[d], a_in, b_in[d], a_out, b_out[d]);
      col_in[d] = c;
      const auto s = static_cast<Cost>(window[d] + c - col_out[d]);
      window[d] = s;
      const Cost lm = lanes.min[k], la = lanes.arg[k], l2 = lanes.second[k], di = iota[d], dd = down[d];
      const Cost displaced = s < lm ? lm : s;
      lanes.second[k] = displaced < l2 ? displaced : l2;
      const Cost lane_key = s < lm ? di : Cost{0};
      lanes.arg[k] = lane_key > la ? lane_key : la;
      lanes.min[k] = s < lm ? s : lm;
      // For one target pixel, later reference pixels pair at smaller d.
      const Cost tm = target_min[d], tk = target_key[d];
      const Cost key = s < tm ? dd : Cost{0};
      target_key[d] = key > tk ? key : tk;
      target_min[d] = s < tm ? s : tm;
    }
}

struct Winner {
  Cost cost;
  int d;
  Cost runner_up;  // smallest sum away from d and its two neighbours
};

RAPPORT_KERNEL Winner pick(const Lanes& lanes) noexcept {
  Cost m[kLanes], first[kLanes], away[kLanes];
  for (int k = 0; k < kLanes; ++k) m[k] = lanes.min[k];
  const Cost best = min_of(m);
  for (int k = 0; k < kLanes; ++k) {
    const Cost lm = lanes.min[k], la = lanes.arg[k];
    first[k] = lm == best ? la : kMaxCost;  // ties: the smallest d, as a scan
  }
  const Cost d = min_of(first);
  for (int k = 0; k < kLanes; ++k) {
    const auto rel = static_cast<std::uint16_t>(lanes.arg[k] - d + 1);  // 0, 1, 2: a neighbour
    const Cost lm = lanes.min[k], l2 = lanes.second[k];
    away[k] = rel <= 2 ? l2 : lm;
  }
  return {best, d, min_of(away)};
}

// The winning disparity index, or -1 when the range's edge or the
// uniqueness test rejects it. `last`: the largest disparity index searched.
RAPPORT_KERNEL int choose(const Lanes& lanes, int last, int uniqueness_ratio) noexcept {
  const Winner w = pick(lanes);
  // A winner at either end of the range may only be where a cost still
  // falling beyond it was cut off (a person nearer than the range reaches,
  // or whose match lies past the target image's edge).
  if (w.d == 0 || w.d == last) return -1;
  // StereoBM's uniqueness test: no sum away from the winner's neighbours
  // within uniqueness_ratio % of the best.
  if (uniqueness_ratio > 0 && w.runner_up <= w.cost + w.cost * uniqueness_ratio / 100) return -1;
  return w.d;
}

// The lanes of a pixel near the image's edge, where the target image holds
// only disparities 0 .. dmax of the range: slide()'s over those. The window
// sums beyond dmax pair with pixels past the target's edge, and count as
// the largest cost.
RAPPORT_KERNEL void lanes_within(const Cost* __restrict window, const Cost* __restrict iota, int dmax, int ndisp,
                                 Lanes& out) noexcept {
  // Locals, not `out`'s arrays: GCC keeps them in registers and vectorises.
  Cost mn[kLanes], arg[kLanes], second[kLanes];
  for (int k = 0; k < kLanes; ++k) {
    mn[k] = second[k] = kMaxCost;
    arg[k] = 0;
  }
  const auto last = static_cast<Cost>(dmax);
  for (int d0 = 0; d0 < ndisp; d0 += kLanes)
    for (int k = 0; k < kLanes; ++k) {
      const int d = d0 + k;
      const Cost di = iota[d], w = window[d];
      // All ones past dmax, else 0: bit operations, which GCC vectorises
      // where a select on the comparison stays a branch.
      const auto past = static_cast<Cost>((last - di) >> 15);
      const auto s = static_cast<Cost>((w & ~past) | (kMaxCost & past));
      const Cost lm = mn[k], la = arg[k], l2 = second[k];
      const Cost displaced = s < lm ? lm : s;
      second[k] = displaced < l2 ? displaced : l2;
      const Cost lane_key = s < lm ? di : Cost{0};
      arg[k] = lane_key > la ? lane_key : la;
      mn[k] = s < lm ? s : lm;
    }
  for (int k = 0; k < kLanes; ++k) {
    out.min[k] = mn[k];
    out.arg[k] = arg[k];
    out.second[k] = second[k];
  }
}

// Sub-pixel offset of the winner, x16 and rounded, from the costs either side:
// the vertex of the symmetric V through them (equiangular fit, as StereoBM).
// A SAD cost grows linearly, not quadratically, away from a true match; a
// parabola here pulls the estimate towards whole pixels (7.25 px read as
// 7.125) and raises the median depth error on the synthetic world (tests/
// stereo Stereo.SyntheticDepthMatchesTruthInTheReferenceImage prints it).
int subpixel16(int c_minus, int c0, int c_plus) noexcept {
  const int slope = std::max(c_minus, c_plus) - c0;  // >= 0: c0 is the minimum
  if (slope <= 0) return 0;
  const int num = 8 * (c_minus - c_plus);  // 16 * (c- - c+) / (2 * slope)
  return (num >= 0 ? num + slope / 2 : num - slope / 2) / slope;
}

}  // namespace

Status SadMatcher::init(const StereoConfig& config, cv::Size size, Reference reference) {
  if (auto s = config.validate(); !s) return s;
  config_ = config;
  mirrored_ = reference == Reference::Left;
  width_ = size.width;
  height_ = size.height;
  radius_ = config.block_size / 2;
  ndisp_ = config.num_disparities;
  const int min_d = config.min_disparity;
  x_first_ = radius_ + std::max(0, -min_d);
  const int x_full = width_ - 1 - radius_ - std::max(0, min_d + ndisp_ - 1);
  x_full_ = x_full - x_first_ + 1;
  // x_full_ >= 1 also gives the width >= 18 the prefilter needs.
  if (x_full_ < 1 || height_ < config.block_size)
    return Status::error("image too small for num_disparities, min_disparity and block_size");
  // Past x_full the target holds only part of the range; a pixel is matched
  // while it holds disparities 0 .. 2 at least (a winner needs both
  // neighbours).
  const int x_last = std::max(x_full, std::min(width_ - 1 - radius_, width_ - 3 - radius_ - min_d));
  x_count_ = x_last - x_first_ + 1;
  if ((min_d + ndisp_) * 16 > kMaxCost || (min_d - 1) * 16 < std::numeric_limits<std::int16_t>::min())
    return Status::error("min_disparity out of range");
  col_count_ = x_count_ + 2 * radius_;
  invalid_ = static_cast<std::int16_t>((min_d - 1) * 16);

  const auto area = static_cast<std::size_t>(size.area());
  const auto nd = static_cast<std::size_t>(ndisp_);
  if (mirrored_) {
    mirror_ref_.create(size, CV_8UC1);
    mirror_tgt_.create(size, CV_8UC1);
  }
  pre_ref_.assign(area, 0);
  // The edge columns' kernels read up to a block of disparities past a row's
  // end (the next row's start, or this padding after the last row);
  // lanes_within() drops what those bytes pair with.
  pre_tgt_.assign(area + nd, 0);
  // |cap - cap| = 0 for SAD and for texture alike.
  neutral_row_.assign(static_cast<std::size_t>(width_) + nd, static_cast<std::uint8_t>(config.prefilter_cap));
  col_sums_.assign(static_cast<std::size_t>(col_count_) * nd, 0);
  zero_col_.assign(nd, 0);
  window_.assign(nd, 0);
  tex_cols_.assign(static_cast<std::size_t>(col_count_), 0);
  target_min_.assign(static_cast<std::size_t>(x_count_) + nd, kMaxCost);
  target_key_.assign(static_cast<std::size_t>(x_count_) + nd, 0);
  iota_.resize(nd);
  down_.resize(nd);
  for (std::size_t d = 0; d < nd; ++d) {
    iota_[d] = static_cast<Cost>(d);
    down_[d] = static_cast<Cost>(nd - d);
  }
  row_disp16_.assign(static_cast<std::size_t>(x_count_), 0);
  row_arg_.assign(static_cast<std::size_t>(x_count_), -1);
  speckle_.init(size);
  return Status::ok();
}

void SadMatcher::compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disp16) noexcept {
  // Matching the mirrored pair from the left image finds, for mirrored left
  // pixel x, the mirrored right image at x + d: so one kernel, always searching
  // towards +x, serves both references with no per-pixel branch.
  const cv::Mat& ref = mirrored_ ? mirror_into(left, mirror_ref_) : right;
  const cv::Mat& tgt = mirrored_ ? mirror_into(right, mirror_tgt_) : left;
  const int cap = config_.prefilter_cap;
  prefilter_xsobel(ref, cap, pre_ref_.data());
  prefilter_xsobel(tgt, cap, pre_tgt_.data());

  std::fill(col_sums_.begin(), col_sums_.end(), Cost{0});
  std::fill(tex_cols_.begin(), tex_cols_.end(), 0);
  const int x0 = x_first_ - radius_, shift = config_.min_disparity;
  const auto span = static_cast<std::size_t>(col_count_ - 1 + ndisp_);  // bytes a kernel row reads from x0
  require_addressable(col_sums_.data(), col_sums_.size() * sizeof(Cost));
  for (int y = 0; y < 2 * radius_; ++y) {
    const std::uint8_t* a = pre_ref_.data() + static_cast<std::ptrdiff_t>(y) * width_;
    const std::uint8_t* b = pre_tgt_.data() + static_cast<std::ptrdiff_t>(y) * width_ + shift;
    require_addressable(b + x0, span);
    require_addressable(neutral_row_.data() + shift + x0, span);
    for (int k = 0; k < col_count_; ++k) {
      const int x = x0 + k;
      move_column(col_sums_.data() + static_cast<std::ptrdiff_t>(k) * ndisp_, a[x], b + x,
                  static_cast<std::uint8_t>(cap), neutral_row_.data() + shift + x, ndisp_);
      tex_cols_[static_cast<std::size_t>(k)] += std::abs(a[x] - cap);
    }
  }

  for (int y = 0; y < height_; ++y) {
    std::int16_t* out = disp16.ptr<std::int16_t>(y);
    std::fill(out, out + width_, invalid_);
    if (y >= radius_ && y < height_ - radius_) match_row(y, out);
  }

  if (config_.speckle_window > 0 && config_.speckle_range >= 0)
    speckle_.apply(disp16, invalid_, config_.speckle_window, config_.speckle_range * 16);
}

void SadMatcher::match_row(int y, std::int16_t* out) noexcept {
  const int r = radius_, nd = ndisp_, cap = config_.prefilter_cap, shift = config_.min_disparity;
  const auto row = [this](const std::vector<std::uint8_t>& img, int yy) {
    return yy >= 0 ? img.data() + static_cast<std::ptrdiff_t>(yy) * width_ : neutral_row_.data();
  };
  // Rows entering and leaving the window; the first window "leaves" the
  // neutral row. Target rows are offset by min_disparity: b[x + d] pairs with a[x].
  const std::uint8_t* a_in = row(pre_ref_, y + r);
  const std::uint8_t* b_in = row(pre_tgt_, y + r) + shift;
  const std::uint8_t* a_out = row(pre_ref_, y - r - 1);
  const std::uint8_t* b_out = row(pre_tgt_, y - r - 1) + shift;
  const int x0 = x_first_ - r;
  Cost* cols = col_sums_.data();
  // What the (uninstrumented, under ASan) kernels below index: column k and
  // target pixel i + d for d < nd, k < col_count_, i < x_count_.
  const auto span = static_cast<std::size_t>(col_count_ - 1 + nd);
  const auto cost_bytes = [](std::size_t n) { return n * sizeof(Cost); };
  require_addressable(b_in + x0, span);
  require_addressable(b_out + x0, span);
  require_addressable(cols, cost_bytes(static_cast<std::size_t>(col_count_) * static_cast<std::size_t>(nd)));
  require_addressable(target_min_.data(),
                      cost_bytes(static_cast<std::size_t>(x_count_) - 1 + static_cast<std::size_t>(nd)));
  require_addressable(target_key_.data(),
                      cost_bytes(static_cast<std::size_t>(x_count_) - 1 + static_cast<std::size_t>(nd)));
  for (const Cost* v : {window_.data(), zero_col_.data(), iota_.data(), down_.data()})
    require_addressable(v, cost_bytes(static_cast<std::size_t>(nd)));
  const auto column = [&](int k) { return cols + static_cast<std::ptrdiff_t>(k) * nd; };
  const auto texture_in = [&](int x) { return std::abs(a_in[x] - cap) - std::abs(a_out[x] - cap); };

  // The first 2r columns of the first window.
  Cost* win = window_.data();
  std::fill(win, win + nd, Cost{0});
  int texture = 0;
  for (int k = 0; k < 2 * r; ++k) {
    const int x = x0 + k;
    Cost* col = column(k);
    move_column(col, a_in[x], b_in + x, a_out[x], b_out + x, nd);
    for (int d = 0; d < nd; ++d) win[d] = static_cast<Cost>(win[d] + col[d]);
    tex_cols_[static_cast<std::size_t>(k)] += texture_in(x);
    texture += tex_cols_[static_cast<std::size_t>(k)];
  }

  std::fill(target_min_.begin(), target_min_.end(), kMaxCost);
  std::fill(target_key_.begin(), target_key_.end(), Cost{0});
  for (int i = 0; i < x_count_; ++i) {
    const int k_in = i + 2 * r, x = x0 + k_in;
    const Cost* col_out = i > 0 ? column(i - 1) : zero_col_.data();
    // Past x_full_ the target's edge cuts the range at `last`. The entering
    // column's first pixel is this one, and the window's pixels to come hold
    // less: neither needs the sums beyond, so the kernels stop at the block
    // that holds `last` (and lanes_within() drops the rest of that block).
    int last = nd - 1, reach = nd;
    if (i >= x_full_) {
      last = width_ - 1 - r - x_first_ - i - shift;
      reach = std::min(nd, (last + kLanes) / kLanes * kLanes);
    }
    Lanes lanes;
    // Two calls: one whose range is the same on every column keeps the
    // kernel as GCC vectorises it best (one call for both was slower on the
    // full columns too; bench_stereo).
    if (i < x_full_) {
      slide(column(k_in), col_out, win, target_min_.data() + i, target_key_.data() + i, iota_.data(), down_.data(),
            a_in[x], b_in + x, a_out[x], b_out + x, nd, lanes);
    } else {
      slide(column(k_in), col_out, win, target_min_.data() + i, target_key_.data() + i, iota_.data(), down_.data(),
            a_in[x], b_in + x, a_out[x], b_out + x, reach, lanes);
      lanes_within(win, iota_.data(), last, reach, lanes);
    }
    const auto ki = static_cast<std::size_t>(k_in);
    tex_cols_[ki] += texture_in(x);
    texture += tex_cols_[ki] - (i > 0 ? tex_cols_[static_cast<std::size_t>(i - 1)] : 0);
    const int d = texture < config_.texture_threshold ? -1 : choose(lanes, last, config_.uniqueness_ratio);
    row_arg_[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(d);
    if (d >= 0)
      row_disp16_[static_cast<std::size_t>(i)] = static_cast<std::int16_t>((config_.min_disparity + d) * 16 +
                                                                           subpixel16(win[d - 1], win[d], win[d + 1]));
  }

  // Left-right check: the target pixel this one matched must, searching back
  // over all reference pixels, find (nearly) the same disparity.
  const int max_diff = config_.disp12_max_diff;
  for (int i = 0; i < x_count_; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    const int d = row_arg_[iu];
    if (d < 0) continue;
    const int target_d = nd - target_key_[iu + static_cast<std::size_t>(d)];
    if (max_diff >= 0 && std::abs(target_d - d) > max_diff) continue;
    const int x = x_first_ + i;
    out[mirrored_ ? width_ - 1 - x : x] = row_disp16_[iu];
  }
}

}  // namespace rapport::perception::detail
