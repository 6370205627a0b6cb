// Colour models of the trackers (thesis Sec. 2.2.2, Eq. 2.1-2.2, Sec. 3.2.1
// Eq. 3.12): HSV histograms of n_h x n_s hue/saturation bins plus n_v value
// bins for pixels whose chromaticity is unreliable, compared with the
// Bhattacharyya coefficient and adapted with alpha = 1 - rho.
//
// The per-frame work is split so N trackers x 50 particles stay cheap: one
// HsvQuantiser pass turns the frame into an image of bin indices, shared by
// every tracker; each particle then only walks its ellipses' rows in that
// image (accumulate). Nothing here allocates after init().
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/hal/status.hpp"
#include "rapport/perception/people/projection.hpp"

namespace rapport::perception {

// Histogram layout. Chromatic pixels (V in [v_min, v_max] and S >= s_min) go to
// bin h * n_s + s; the rest (too dark, too bright or too grey for hue to mean
// anything) to n_h * n_s + v. Hue bins split [0, 360) degrees evenly from 0
// (red), saturation bins split [s_min, 1], value bins split [0, 1].
//
// Defaults: 8 x 8 + 4 = 68 bins is Nummiaro et al.'s 8x8 hue/saturation grid
// with a coarse value tail; hue bins of 45 degrees keep skin (5-40 deg) in one
// bin. v_min = 0.12 (V < 31/255): sensor noise of ~2 grey levels on a channel
// there moves hue by tens of degrees. v_max = 0.95 (V > 242): a channel near
// clipping distorts hue, so even saturated highlights count by brightness. s_min = 0.12: below it hue is noise (white
// walls, grey shirts), so such pixels are described by brightness only.
struct HsvBins {
  int n_h = 8, n_s = 8, n_v = 4;
  float v_min = 0.12f, v_max = 0.95f, s_min = 0.12f;

  // n_h, n_s, n_v >= 1, size() <= ColourHistogram::kMaxBins,
  // 0 <= v_min < v_max <= 1, 0 <= s_min < 1.
  Status validate() const;
  int size() const { return n_h * n_s + n_v; }
};

// The bin of a colour, exactly. Works on OpenCV's 8-bit HSV (H in 0..179 =
// degrees / 2, S and V in 0..255), and computes that HSV from BGR with the
// integer arithmetic of cv::cvtColor(COLOR_BGR2HSV), so both routes agree.
class HsvBinning {
 public:
  Status init(const HsvBins& bins);
  const HsvBins& bins() const noexcept { return bins_; }

  int from_hsv(int h, int s, int v) const noexcept {
    return chroma_ok_[static_cast<std::size_t>(v)] && s >= s_lo_
               ? hue_bin_[static_cast<std::size_t>(h)] + sat_bin_[static_cast<std::size_t>(s)]
               : value_bin_[static_cast<std::size_t>(v)];
  }
  int from_bgr(int b, int g, int r) const noexcept;

 private:
  HsvBins bins_{};
  int s_lo_ = 256;
  // Indexed by the 8-bit H, S, V; entries already scaled to bin offsets.
  std::array<std::uint8_t, 256> hue_bin_{}, sat_bin_{}, value_bin_{};
  std::array<bool, 256> chroma_ok_{};
};

// Turns a BGR frame into a CV_8UC1 image of bin indices, once per frame, by
// one lookup per pixel in a table of all 2^24 BGR colours (16 MB, built at
// init), so the output equals cvtColor + HsvBinning::from_hsv pixel for pixel.
//
// Why not a 32^3 table of 5-bit cells: with 68 bins over half the cells are
// cut by a bin boundary (saturation bins are 0.11 wide; a cell spans ~0.04 of
// S), so the cell centre's bin is wrong for many pixels of both random and
// synthetic frames; falling back to the exact integer path in those cells
// ran slower than cvtColor on sensor-noisy frames (unpredictable branches).
// The frame's colours are spatially coherent, so the table's working set per
// frame is a small fraction of it. Indices fit 8 bits because
// ColourHistogram holds at most 256 bins.
class HsvQuantiser {
 public:
  // Builds the table (start-up only: every colour is binned once) and the image.
  Status init(cv::Size size, const HsvBins& bins);
  // CV_8UC3 BGR of the init size; false (bins() untouched) otherwise.
  bool quantise(const cv::Mat& bgr) noexcept;
  const cv::Mat& bins() const noexcept { return bins_; }
  const HsvBinning& binning() const noexcept { return binning_; }

 private:
  HsvBinning binning_;
  std::vector<std::uint8_t> lut_;  // index b << 16 | g << 8 | r
  cv::Mat bins_;
};

// A colour model q (Eq. 2.1) of at most kMaxBins bins, fixed size: copyable
// into particle arrays, never allocates.
struct ColourHistogram {
  static constexpr int kMaxBins = 256;
  std::array<float, kMaxBins> bin{};
  int count = 0;      // bins in use (HsvBins::size())
  float total = 0.f;  // sum of bin[]; 1 once normalised

  ColourHistogram() = default;
  explicit ColourHistogram(int bins) noexcept { reset(bins); }
  void reset(int bins) noexcept;  // sets count (clamped to [0, kMaxBins]) and clears
  void clear() noexcept;          // all kMaxBins bins, so a stale count cannot leave residue
  void normalise() noexcept;      // no-op on an empty histogram
  bool empty() const noexcept { return !(total > 0.f); }

  // Eq. 2.2 on the normalised distributions, sum_u sqrt(p_u q_u) / sqrt(P Q):
  // unnormalised histograms compare as their distributions, so regions of
  // different sizes compare directly. In [0, 1]; 0 when either is empty or
  // the counts differ.
  float bhattacharyya(const ColourHistogram& other) const noexcept;

  // model = (1 - alpha) model + alpha observed (Eq. 3.12), on the normalised
  // distributions; the result is normalised. alpha is clamped to [0, 1]. An
  // empty observation keeps the model; an empty model takes the observation.
  void blend(const ColourHistogram& observed, float alpha) noexcept;
  // The thesis' update: blend with alpha = 1 - rho(model, observed), so the
  // model moves further the more the observation differs. Returns alpha.
  float adapt(const ColourHistogram& observed) noexcept;
};

struct AccumulateOptions {
  // Samples every stride-th row and column, on the image grid (y % stride ==
  // 0, x % stride == 0) rather than the ellipse's, so two particles a pixel
  // apart read the same image pixels and differ only at the border. 2 reads a
  // quarter of the pixels of a near torso (~7.5k px at 2 m in 320x240) with a
  // histogram still far denser than its 68 bins.
  int stride = 1;
  // Weights pixels by the Epanechnikov profile 1 - r^2, r the normalised
  // elliptical radius (1 on the border), as Nummiaro et al. do to trust the
  // centre over the border; total then sums weights, not pixels.
  bool kernel = false;
};

// Adds the pixels of `e` (clipped to the image) to `h`, read from a bin image
// (HsvQuantiser::bins()). A pixel counts when it is not occluded, i.e.
// labels == 0 or labels == self_label (pass self_label = 0 for a person not
// drawn in the occlusion map yet), and, with a foreground mask, when the mask
// is non-zero. labels and foreground are CV_8UC1 of the bins' size, or null to
// skip that test. Returns the pixels counted, or -1 (nothing added) when an
// image's type or size does not match. h.count should be the layout's size.
int accumulate(ColourHistogram& h, const cv::Mat& bins, const Ellipse& e, const cv::Mat* labels,
               std::uint8_t self_label, const cv::Mat* foreground, const AccumulateOptions& options = {}) noexcept;

}  // namespace rapport::perception
