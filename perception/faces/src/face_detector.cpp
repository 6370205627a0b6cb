// Per-frame half of FaceDetector: gates, pyramid search, grouping. Nothing
// here allocates: every buffer was sized by init().
#include <algorithm>
#include <cmath>
#include <limits>

#include "detector_impl.hpp"

namespace rapport::perception {
namespace {

// OpenCV's grouping tolerance (GROUP_EPS in cascadedetect.cpp).
constexpr double kGroupEps = 0.2;
// Rows (in level steps) a level resumed in the next frame searches again:
// about half a cascade window, the spread of one face's raw hits.
constexpr int kResumeOverlapRows = 6;

bool is_image(const cv::Mat& m, cv::Size size, int type) {
  return !m.empty() && m.dims == 2 && m.size() == size && m.type() == type;
}

}  // namespace

// One pass over the depth and foreground images: per cell its mean valid depth
// and whether it holds foreground, then which pyramid levels could have a face
// centred in it. Levels are ordered by window width, so a cell at depth Z
// admits one contiguous run of them (z_near and z_far both fall with width).
void FaceDetector::Impl::summarise(const cv::Mat& depth, const cv::Mat& fg, bool gated) {
  const int n_levels = static_cast<int>(levels.size());
  // Ungated, every level shares the foreground's rows: level 0 holds them.
  std::fill(row_lo.begin(), row_lo.end(), static_cast<std::int16_t>(cells_w));
  std::fill(row_hi.begin(), row_hi.end(), static_cast<std::int16_t>(-1));
  for (int cy = 0; cy < cells_h; ++cy) {
    const int y0 = cy * kCell, y1 = std::min(y0 + kCell, image.height);
    for (int cx = 0; cx < cells_w; ++cx) {
      const int x0 = cx * kCell, x1 = std::min(x0 + kCell, image.width);
      const auto ci = static_cast<std::size_t>(cy * cells_w + cx);
      float z = NAN;
      if (!depth.empty()) {
        double acc = 0.0;
        int valid = 0;
        for (int y = y0; y < y1; ++y) {
          const float* d = depth.ptr<float>(y);
          for (int x = x0; x < x1; ++x)
            if (d[x] > 0.f && std::isfinite(d[x])) {
              acc += static_cast<double>(d[x]);
              ++valid;
            }
        }
        // A quarter of the cell must be matched: isolated stereo pixels in a
        // hole are as likely to be mismatches as the face.
        if (4 * valid >= (y1 - y0) * (x1 - x0)) z = static_cast<float>(acc / valid);
      }
      // Height gate: a cell whose point lies outside head heights holds no
      // face centre (y grows downwards: a row below the optical centre is
      // lower than the camera by (y - cy) Z / f).
      bool head_height = true;
      if (gated && cfg.camera_height_m > 0.f && std::isfinite(z)) {
        const double yc = 0.5 * (y0 + y1 - 1);
        const double h = static_cast<double>(cfg.camera_height_m) - (yc - principal_y) * static_cast<double>(z) / focal;
        head_height = h >= static_cast<double>(cfg.face_height_min_m) &&
                      h <= static_cast<double>(cfg.face_height_max_m);
      }
      cell_depth[ci] = z;
      bool any_fg = fg.empty();
      for (int y = y0; y < y1 && !any_fg; ++y) {
        const std::uint8_t* f = fg.ptr<std::uint8_t>(y);
        for (int x = x0; x < x1; ++x) any_fg = any_fg || f[x] != 0;
      }
      int lo = 0, hi = -1;  // admissible levels of this cell (none by default)
      if (any_fg && !gated) {
        lo = 0, hi = n_levels - 1;
      } else if (!head_height) {
        // no level: no face is centred outside head heights
      } else if (any_fg && std::isnan(z)) {
        if (cfg.search_unknown_depth) lo = 0, hi = n_levels - 1;
      } else if (any_fg) {
        // Levels too small for a face at z come first (z_near > z), levels
        // too large last (z > z_far).
        lo = static_cast<int>(std::partition_point(levels.begin(), levels.end(),
                                                   [z](const PyramidLevel& L) { return L.z_near > z; }) -
                              levels.begin());
        hi = static_cast<int>(std::partition_point(levels.begin(), levels.end(),
                                                   [z](const PyramidLevel& L) { return z <= L.z_far; }) -
                              levels.begin()) -
             1;
      }
      cell_level_lo[ci] = static_cast<std::int16_t>(lo);
      cell_level_hi[ci] = static_cast<std::int16_t>(hi);
      // Cells come in row order, left to right: the first admissible one of a
      // row sets its start, each later one its end.
      for (int l = lo; l <= (gated ? hi : std::min(hi, 0)); ++l) {
        const auto r = static_cast<std::size_t>(l * cells_h + cy);
        if (row_hi[r] < 0) row_lo[r] = static_cast<std::int16_t>(cx);
        row_hi[r] = static_cast<std::int16_t>(cx);
      }
    }
  }
  if (!gated)
    for (int l = 1; l < n_levels; ++l) {
      std::copy_n(row_lo.begin(), cells_h, row_lo.begin() + l * cells_h);
      std::copy_n(row_hi.begin(), cells_h, row_hi.begin() + l * cells_h);
    }
}

void FaceDetector::Impl::search_level(int li, const cv::Mat& gray, const cv::Mat& fg, bool cell_gate) {
  const PyramidLevel& L = levels[static_cast<std::size_t>(li)];
  const cv::Size win = cascade.window;
  const int nx = L.size.width - win.width, ny = L.size.height - win.height;  // last window positions
  if (!cell_gate) {
    search_region(li, 0, nx, 0, ny, gray, fg, false);
    return;
  }
  // Bands of consecutive cell rows with admissible cells, each searched over
  // the union of its rows' column extents. Bands whose image regions would
  // overlap (closer than a window) are merged rather than resampled twice.
  const std::int16_t* lo = row_lo.data() + static_cast<std::ptrdiff_t>(li) * cells_h;
  const std::int16_t* hi = row_hi.data() + static_cast<std::ptrdiff_t>(li) * cells_h;
  const int gap_cells = static_cast<int>(static_cast<float>(win.height) * L.scale) / kCell + 1;
  int cy = 0;
  while (cy < cells_h) {
    if (lo[cy] > hi[cy]) {
      ++cy;
      continue;
    }
    int c0 = lo[cy], c1 = hi[cy], last = cy;  // band rows [cy, last]
    for (int end = cy + 1; end < cells_h && end - last <= gap_cells; ++end) {
      if (lo[end] > hi[end]) continue;
      c0 = std::min<int>(c0, lo[end]);
      c1 = std::max<int>(c1, hi[end]);
      last = end;
    }
    // Window positions whose centre cell lies in the band.
    int xa = 0, xb = nx, ya = 0, yb = ny;
    while (xa <= xb && L.cell_x[static_cast<std::size_t>(xa)] < c0) ++xa;
    while (xb >= xa && L.cell_x[static_cast<std::size_t>(xb)] > c1) --xb;
    while (ya <= yb && L.cell_y[static_cast<std::size_t>(ya)] < cy) ++ya;
    while (yb >= ya && L.cell_y[static_cast<std::size_t>(yb)] > last) --yb;
    if (xa <= xb && ya <= yb) search_region(li, xa, xb, ya, yb, gray, fg, true);
    cy = last + 1;
  }
}

// Windows with top-left in [xa, xb] x [ya, yb] of level li.
void FaceDetector::Impl::search_region(int li, int xa, int xb, int ya, int yb, const cv::Mat& gray, const cv::Mat& fg,
                                       bool cell_gate) {
  const PyramidLevel& L = levels[static_cast<std::size_t>(li)];
  const cv::Size win = cascade.window;
  // Keep OpenCV's window grid (multiples of the step) inside the region.
  xa = (xa + L.step - 1) / L.step * L.step;
  ya = (std::max(ya, row_floor) + L.step - 1) / L.step * L.step;
  if (xa > xb || ya > yb) return;
  const cv::Rect roi(xa, ya, xb - xa + win.width, yb - ya + win.height);
  if (li != last_level) ++stats.scales;
  last_level = li;
  if (L.size == image) {
    faces::integral(gray.ptr<std::uint8_t>(roi.y) + roi.x, gray.step, roi.width, roi.height, sum.data(), sqsum.data(),
                    stride);
  } else {
    faces::resize_roi(gray, L.ax, L.ay, roi, level_image.data(), static_cast<std::size_t>(level_step), lines.data());
    faces::integral(level_image.data(), static_cast<std::size_t>(level_step), roi.width, roi.height, sum.data(),
                    sqsum.data(), stride);
  }
  const auto cap = static_cast<int>(raw.size());
  const bool batch = compiled.batches();
  const std::int64_t budget = cfg.max_windows > 0 ? cfg.max_windows : std::numeric_limits<std::int64_t>::max();
  for (int y = ya; y <= yb; y += L.step) {
    if (stats.windows_evaluated >= budget) {
      stopped_row = std::min(stopped_row, y);  // bands run top to bottom: the first one left
      break;
    }
    const auto yi = static_cast<std::size_t>(y);
    const std::int32_t* srow = sum.data() + static_cast<std::ptrdiff_t>(y - roi.y) * stride - roi.x;
    const std::uint32_t* qrow = sqsum.data() + static_cast<std::ptrdiff_t>(y - roi.y) * stride - roi.x;
    const std::uint8_t* fgrow = fg.empty() ? nullptr : fg.ptr<std::uint8_t>(L.centre_px_y[yi]);
    const std::size_t cell_row = static_cast<std::size_t>(L.cell_y[yi]) * static_cast<std::size_t>(cells_w);
    auto gated = [&](int wx) {
      if (!cell_gate) return false;
      const auto xi = static_cast<std::size_t>(wx);
      const std::size_t ci = cell_row + static_cast<std::size_t>(L.cell_x[xi]);
      return li < cell_level_lo[ci] || li > cell_level_hi[ci] || (fgrow && fgrow[L.centre_px_x[xi]] == 0);
    };
    // Windows go through the cascade four at a time when at least two of the
    // four need it; the scan still decides, window by window as OpenCV does,
    // which results count (gates, the skip after a first-stage rejection).
    int batch_x = std::numeric_limits<int>::min();
    int batch_r[4] = {0, 0, 0, 0};
    for (int x = xa; x <= xb; x += L.step) {
      if (gated(x)) {
        ++stats.windows_gated;
        continue;
      }
      int r;
      if (x >= batch_x && x < batch_x + 4 * L.step) {
        r = batch_r[(x - batch_x) / L.step];
      } else {
        bool live[4] = {true, false, false, false};
        int nlive = 1;
        if (batch && x + 3 * L.step <= xb)
          for (int k = 1; k < 4; ++k) nlive += live[k] = !gated(x + k * L.step);
        if (nlive >= 2) {
          compiled.evaluate4(srow + x, qrow + x, L.step, live, batch_r);
          batch_x = x;
          r = batch_r[0];
        } else {
          r = compiled.evaluate(srow + x, qrow + x);
        }
      }
      ++stats.windows_evaluated;
      if (r > 0) {
        if (nraw < cap) {
          raw[static_cast<std::size_t>(nraw++)] = cv::Rect(cvRound(static_cast<float>(x) * L.scale),
                                                           cvRound(static_cast<float>(y) * L.scale), L.rect.width,
                                                           L.rect.height);
        } else {
          ++stats.dropped_detections;
        }
      }
      // detectMultiScale's shortcut, kept for parity: a window the first stage
      // rejects makes a face at the next position unlikely, so it is skipped.
      if (r == 0) x += L.step;
    }
  }
}

std::span<const FaceCandidate> FaceDetector::Impl::finish(bool have_depth) {
  stats.raw_detections = nraw;
  const int m = grouper.group(std::span<const cv::Rect>(raw.data(), static_cast<std::size_t>(nraw)), cfg.min_neighbours,
                              kGroupEps, std::span<faces::GroupedRect>(grouped));
  const auto end = grouped.begin() + m;
  // Largest first; ties broken by position so the order is deterministic.
  std::sort(grouped.begin(), end, [](const faces::GroupedRect& a, const faces::GroupedRect& b) {
    if (a.rect.area() != b.rect.area()) return a.rect.area() > b.rect.area();
    if (a.rect.y != b.rect.y) return a.rect.y < b.rect.y;
    return a.rect.x < b.rect.x;
  });
  const int n = std::min(m, static_cast<int>(result.size()));
  for (int i = 0; i < n; ++i) {
    const faces::GroupedRect& g = grouped[static_cast<std::size_t>(i)];
    FaceCandidate& c = result[static_cast<std::size_t>(i)];
    c.rect = g.rect;
    c.neighbours = g.neighbours;
    c.depth_m = NAN;
    if (have_depth) {
      const int px = std::clamp(g.rect.x + g.rect.width / 2, 0, image.width - 1);
      const int py = std::clamp(g.rect.y + g.rect.height / 2, 0, image.height - 1);
      c.depth_m = cell_depth[static_cast<std::size_t>((py / kCell) * cells_w + px / kCell)];
    }
  }
  return {result.data(), static_cast<std::size_t>(n)};
}

std::span<const FaceCandidate> FaceDetector::detect(const cv::Mat& gray, const cv::Mat& depth,
                                                    const cv::Mat& foreground) {
  if (!impl_) return {};
  Impl& d = *impl_;
  d.stats = {};
  d.nraw = 0;
  d.last_level = -1;
  if (!d.ready || !is_image(gray, d.image, CV_8UC1) || (!depth.empty() && !is_image(depth, d.image, CV_32FC1)) ||
      (!foreground.empty() && !is_image(foreground, d.image, CV_8UC1))) {
    d.stats.input_ok = false;
    return {};
  }
  const bool have_depth = !depth.empty();
  const bool gated = d.cfg.depth_gate && have_depth;
  if (have_depth || !foreground.empty()) d.summarise(depth, foreground, gated);
  const int n = static_cast<int>(d.levels.size());
  const std::int64_t budget = d.cfg.max_windows > 0 ? d.cfg.max_windows : std::numeric_limits<std::int64_t>::max();
  const int start = n > 0 ? d.first_level % n : 0;
  d.first_level = start;
  for (int k = 0; k < n; ++k) {
    const int li = (start + k) % n;
    // Below the cascade window only where depth says a far face could be:
    // searching 2x-upscaled images blindly would cost ~4x the whole pyramid.
    if (d.levels[static_cast<std::size_t>(li)].upscaled && !(gated && d.far_search)) continue;
    d.row_floor = k == 0 ? d.first_row : 0;
    d.stopped_row = std::numeric_limits<int>::max();
    d.search_level(li, gray, foreground, gated || !foreground.empty());
    if (d.stats.windows_evaluated >= budget) {
      // Out of windows during level li. resume_rows: the next frame resumes
      // it at the row where this one stopped, less a margin of rows so that
      // a face there still gathers its neighbours in one frame -- unless the
      // margin would take it back to where it started (no progress). Else it
      // starts there, or past it if it alone took the whole budget (else it
      // would starve the others).
      d.stats.budget_exhausted = true;
      d.first_level = li;
      d.first_row = 0;
      if (!d.cfg.resume_rows) {
        if (li == start) d.first_level = li + 1;
      } else if (d.stopped_row != std::numeric_limits<int>::max()) {
        const int back = d.stopped_row - kResumeOverlapRows * d.levels[static_cast<std::size_t>(li)].step;
        d.first_row = back > d.row_floor ? back : d.stopped_row;
      } else {
        d.first_level = li + 1;  // the level's last row used the budget up: it is done
      }
      break;
    }
  }
  d.row_floor = 0;
  if (!d.stats.budget_exhausted) d.first_row = 0;
  if (!d.stats.budget_exhausted) d.first_level = 0;
  return d.finish(have_depth);
}

}  // namespace rapport::perception
