#include "silhouette_head.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>

#include "condensation_internal.hpp"

namespace rapport::perception::detail {

namespace {

constexpr int kMaxColumns = 64;

// A head cut by the image's top: its centre column is the middle of the run
// of columns that reach row 0. The columns just beyond that run, where the
// head's outline comes back into the image, say where its centre row is: a
// column at dx from the centre tops out at yc - b sqrt(1 - (dx/a)^2) for a
// head ellipse of half-axes a, b. Columns inside the run that top out lower
// are holes in the depth, not outline. y is nothing when no column beyond
// the run shows the outline (the head cut at or above its widest).
struct CutHead {
  float x = 0.f;
  std::optional<float> y;
};

CutHead cut_head(std::span<const int> top, std::span<const int> top_x, float band, float head_w,
                 float head_h) noexcept {
  int first = -1, last = -1;
  for (std::size_t i = 0; i < top.size(); ++i)
    if (top[i] == 0) {
      if (first < 0) first = static_cast<int>(i);
      last = static_cast<int>(i);
    }
  CutHead h;
  h.x = 0.5f * static_cast<float>(top_x[static_cast<std::size_t>(first)] + top_x[static_cast<std::size_t>(last)]);
  std::array<float, kMaxColumns + 1> yc{};
  std::size_t n = 0;
  const float a = 0.5f * head_w, b = 0.5f * head_h;
  const auto outline = [&](std::size_t i) {
    const float u = (static_cast<float>(top_x[i]) - h.x) / a;
    // Past the head's side, or where the outline is too steep to say much.
    if (std::fabs(u) > 0.95f || static_cast<float>(top[i]) > band) return false;
    yc[n++] = static_cast<float>(top[i]) + b * std::sqrt(1.f - u * u);
    return true;
  };
  for (int i = first - 1; i >= 0 && outline(static_cast<std::size_t>(i)); --i) {
  }
  for (auto i = static_cast<std::size_t>(last) + 1; i < top.size() && outline(i); ++i) {
  }
  if (n == 0) return h;
  std::nth_element(yc.begin(), yc.begin() + static_cast<std::ptrdiff_t>(n / 2),
                   yc.begin() + static_cast<std::ptrdiff_t>(n));
  h.y = yc[n / 2];
  return h;
}

}  // namespace

std::optional<cv::Point2f> silhouette_head(cv::Point2f guess, float face_depth_m, const FrameInputs& in,
                                           std::uint8_t self, const BodyModel& body,
                                           const hal::StereoCalibration& calib, const SilhouetteHeadConfig& config,
                                           std::optional<float> cut_row) noexcept {
  if (!in.depth || !in.foreground || !(face_depth_m > 0.f) || !std::isfinite(guess.x) || !std::isfinite(guess.y))
    return std::nullopt;
  const float zc = head_centre_depth(face_depth_m, body);
  const float head_w = static_cast<float>(calib.fx) * body.head_width_m / zc;
  const float head_h = static_cast<float>(calib.fy) * body.head_height_m / zc;
  const int cols = in.depth->cols, rows = in.depth->rows;
  const int x0 = std::max(0, static_cast<int>(std::floor(guess.x - config.search_head_widths * head_w)));
  const int x1 = std::min(cols - 1, static_cast<int>(std::ceil(guess.x + config.search_head_widths * head_w)));
  const int y0 = std::max(0, static_cast<int>(std::floor(guess.y - 1.5f * head_h)));
  const int y1 = std::min(rows - 2, static_cast<int>(std::ceil(guess.y + 1.0f * head_h)));
  if (x1 < x0 || y1 <= y0) return std::nullopt;
  // Columns on a grid fine enough for kMaxColumns across the search.
  const int step = std::max(1, (x1 - x0 + kMaxColumns) / kMaxColumns);
  const cv::Mat* labels = in.occlusion ? &in.occlusion->labels() : nullptr;
  // The surface seen spans the face to the back of the head and the shoulders.
  // In a column without any depth (at the image's side, where the other
  // camera does not see what stands at the person's depth) foreground alone
  // counts; elsewhere the pixel must be matched at the person's depth.
  const float z_ref = face_depth_m + 0.05f;
  bool blind = false;
  const auto unclaimed = [&](int x, int y) {
    return !labels || condensation_detail::is_free(labels->ptr<std::uint8_t>(y)[x], self);
  };
  const auto person = [&](int x, int y) {
    const float d = in.depth->ptr<float>(y)[x];
    if (!in.foreground->ptr<std::uint8_t>(y)[x]) return false;
    if (std::isfinite(d) ? std::fabs(d - z_ref) > config.max_dz_m : !blind) return false;
    return unclaimed(x, y);
  };
  const auto no_depth_person = [&](int x, int y) {
    return in.foreground->ptr<std::uint8_t>(y)[x] && !std::isfinite(in.depth->ptr<float>(y)[x]) && unclaimed(x, y);
  };
  const int max_blind = std::max(2, static_cast<int>(config.max_blind_heads * head_h));

  std::array<int, kMaxColumns + 1> top{}, top_x{};
  int n = 0;
  for (int x = x0; x <= x1 && n < static_cast<int>(top.size()); x += step) {
    blind = true;
    for (int y = y0; y <= y1 && blind; ++y) blind = !std::isfinite(in.depth->ptr<float>(y)[x]);
    for (int y = y0; y < y1; ++y) {
      // Two pixels in a row: one stray stereo match is not a crown.
      if (person(x, y) && person(x, y + 1)) {
        // Straight above, foreground without depth is still the person: hair
        // too plain to match, or the rows at the image's top that the stereo
        // window cannot reach. A head cut there then has its crown on the
        // first row, not under the blind rows.
        int t = y;
        while (t > y0 && y - t < max_blind && no_depth_person(x, t - 1)) --t;
        if (y - t >= max_blind) break;  // a long run without depth is no evidence of a crown
        top[static_cast<std::size_t>(n)] = t;
        top_x[static_cast<std::size_t>(n)] = x;
        ++n;
        break;
      }
    }
  }
  const float need = config.min_columns * head_w / static_cast<float>(step);
  if (static_cast<float>(n) < std::max(need, 2.f)) return std::nullopt;
  // The crown: a low percentile of the tops, robust to one spike above it.
  std::array<int, kMaxColumns + 1> sorted = top;
  const auto k = static_cast<std::ptrdiff_t>(n / 10);
  std::nth_element(sorted.begin(), sorted.begin() + k, sorted.begin() + n);
  const int crown = sorted[static_cast<std::size_t>(k)];
  // Already the person on the first row searched: the crown is above the
  // search, the guess far too low; or the head is cut by the image's top.
  const bool cut = crown == 0;
  if (crown <= y0 && !cut) return std::nullopt;
  const float band = static_cast<float>(crown) + head_h / 3.f;
  float sum_x = 0.f;
  int m = 0, left = x1, right = x0;
  for (int i = 0; i < n; ++i)
    if (static_cast<float>(top[static_cast<std::size_t>(i)]) <= band) {
      const int x = top_x[static_cast<std::size_t>(i)];
      sum_x += static_cast<float>(x);
      left = std::min(left, x);
      right = std::max(right, x);
      ++m;
    }
  if (static_cast<float>(m) < std::max(need, 2.f)) return std::nullopt;
  // A band much wider than a head is a shoulder line or two people, not a
  // head; a crown far from the guess is someone's torso under a hidden head.
  if (static_cast<float>(right - left) > config.max_width_heads * head_w) return std::nullopt;
  cv::Point2f head(sum_x / static_cast<float>(m), static_cast<float>(crown) + 0.5f * head_h);
  if (cut) {
    const CutHead h = cut_head(std::span(top.data(), n), std::span(top_x.data(), n), band, head_w, head_h);
    head = {h.x, cut_row ? *cut_row : h.y.value_or(guess.y)};
  }
  if (std::fabs(head.x - guess.x) > config.max_shift_heads * head_w ||
      std::fabs(head.y - guess.y) > config.max_shift_heads * head_h)
    return std::nullopt;
  return head;
}

}  // namespace rapport::perception::detail
