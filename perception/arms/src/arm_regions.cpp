#include "rapport/perception/arms/arm_regions.hpp"

#include <algorithm>
#include <cmath>

namespace rapport::perception::arms {

namespace {

int cells_over(float length_m, float cell_m) { return static_cast<int>(std::ceil(length_m / cell_m - 1e-4f)); }

Cells occupied(const std::array<std::uint16_t, kMaxCells>& n, const std::array<std::uint16_t, kMaxCells>& hit,
               int cells, float fill) noexcept {
  Cells c;
  for (int i = 0; i < cells; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (n[k] > 0 && static_cast<float>(hit[k]) >= fill * static_cast<float>(n[k])) c.set(k);
  }
  return c;
}

}  // namespace

Status ArmsConfig::validate() const {
  const auto in = [](float v, float lo, float hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!in(cell_m, 0.02f, 0.5f)) return Status::error("arms: cell_m must be in [0.02, 0.5] m");
  if (!in(sample_m, 0.005f, cell_m)) return Status::error("arms: sample_m must be in [0.005 m, cell_m]");
  if (!in(cell_fill, 0.f, 1.f)) return Status::error("arms: cell_fill must be in [0, 1]");
  if (!(raised_inner_m >= 0 && raised_outer_m > raised_inner_m && raised_top_m > raised_bottom_m))
    return Status::error("arms: the raised region is empty");
  if (!(extended_half_width_m > 0 && extended_top_m > extended_bottom_m && max_ahead_m > min_ahead_m &&
        min_ahead_m >= 0))
    return Status::error("arms: the extended region is empty");
  if (!in(ahead_disparity_px, 0.f, 16.f)) return Status::error("arms: ahead_disparity_px must be in [0, 16]");
  if (!in(front_block_m2, 0.f, 4.f)) return Status::error("arms: front_block_m2 must be in [0, 4] m^2");
  if (!in(arm_depth_tolerance_m, 0.f, 2.f)) return Status::error("arms: arm_depth_tolerance_m must be in [0, 2] m");
  if (!in(beside_fill, 0.f, 1.f) || !(beside_top_m > beside_bottom_m))
    return Status::error("arms: the beside region is empty or beside_fill is outside [0, 1]");
  return Status::ok();
}

Status ArmRegions::init(const ArmsConfig& config, const hal::StereoCalibration& calib) {
  if (Status s = config.validate(); !s) return s;
  config_ = config;
  calib_ = calib;
  raised_cols_ = cells_over(config.raised_outer_m - config.raised_inner_m, config.cell_m);
  raised_rows_ = cells_over(config.raised_top_m - config.raised_bottom_m, config.cell_m);
  extended_cols_ = cells_over(config.extended_half_width_m, config.cell_m);
  extended_rows_ = cells_over(config.extended_top_m - config.extended_bottom_m, config.cell_m);
  if (raised_cells() > kMaxCells || extended_cells() > kMaxCells)
    return Status::error("arms: a region has more than 128 cells; make cell_m larger");
  return Status::ok();
}

float ArmRegions::torso_depth(const cv::Mat& depth, const cv::Mat& labels, cv::Point2f head_px, float z,
                              std::uint8_t label, float fallback) noexcept {
  // The torso: the middle of the body, below the shoulders, above the hips.
  const float fx = static_cast<float>(calib_.fx) / z, fy = static_cast<float>(calib_.fy) / z;  // px per metre
  const int step = std::max(1, static_cast<int>(config_.sample_m * fx));
  const int u0 = std::max(0, static_cast<int>(head_px.x - 0.15f * fx));
  const int u1 = std::min(depth.cols, static_cast<int>(head_px.x + 0.15f * fx) + 1);
  const int v0 = std::max(0, static_cast<int>(head_px.y + 0.25f * fy));
  const int v1 = std::min(depth.rows, static_cast<int>(head_px.y + 0.65f * fy) + 1);
  histogram_.fill(0);
  const float lo = fallback - 1.f;
  int total = 0;
  for (int v = v0; v < v1; v += step) {
    const float* d = depth.ptr<float>(v);
    const std::uint8_t* l = labels.ptr<std::uint8_t>(v);
    for (int u = u0; u < u1; u += step) {
      if (l[u] != label || !std::isfinite(d[u])) continue;
      const int b = static_cast<int>((d[u] - lo) / 0.02f);
      if (b < 0 || b >= kDepthBins) continue;
      ++histogram_[static_cast<std::size_t>(b)];
      ++total;
    }
  }
  if (total < 8) return fallback;  // too little torso seen to say
  int seen = 0;
  for (int b = 0; b < kDepthBins; ++b) {
    seen += histogram_[static_cast<std::size_t>(b)];
    if (2 * seen >= total) return lo + (static_cast<float>(b) + 0.5f) * 0.02f;
  }
  return fallback;
}

ArmsMeasurement ArmRegions::measure(const cv::Mat& depth, const cv::Mat& labels, const cv::Mat& foreground,
                                    cv::Point2f head_px, float depth_m, std::uint8_t label) noexcept {
  ArmsMeasurement m;
  if (label == 0 || !(depth_m > 0.1f) || !std::isfinite(head_px.x) || !std::isfinite(head_px.y) || depth.empty() ||
      depth.type() != CV_32FC1 || labels.size() != depth.size() || foreground.size() != depth.size() ||
      labels.type() != CV_8UC1 || foreground.type() != CV_8UC1)
    return m;
  const ArmsConfig& c = config_;
  const float z = depth_m;
  m.torso_depth_m = torso_depth(depth, labels, head_px, z, label, z);
  const float zt = m.torso_depth_m;
  // Nearer than the torso by more than the stereo can blur: Z^2 / (f b) per
  // pixel of disparity.
  const float error = c.ahead_disparity_px * zt * zt / static_cast<float>(calib_.fx * calib_.baseline_m);
  const float ahead_min = std::max(c.min_ahead_m, error), ahead_max = c.max_ahead_m;
  const float arm_tolerance = c.arm_depth_tolerance_m + error;
  if (ahead_min >= ahead_max) return m;  // too far to tell an arm from the torso

  for (int s = 0; s < 2; ++s) {
    raised_n_[static_cast<std::size_t>(s)].fill(0);
    raised_hit_[static_cast<std::size_t>(s)].fill(0);
    extended_n_[static_cast<std::size_t>(s)].fill(0);
    extended_hit_[static_cast<std::size_t>(s)].fill(0);
  }
  beside_n_.fill(0);
  beside_hit_.fill(0);
  const float mx = static_cast<float>(calib_.fx) / z, my = static_cast<float>(calib_.fy) / z;  // px per metre
  const int step = std::max(1, static_cast<int>(c.sample_m * mx));
  const float sample_area = static_cast<float>(step * step) / (mx * my);
  const float reach = std::max(c.raised_outer_m, c.extended_half_width_m);
  const int u0 = std::max(0, static_cast<int>(std::floor(head_px.x - reach * mx)));
  const int u1 = std::min(depth.cols, static_cast<int>(std::ceil(head_px.x + reach * mx)) + 1);
  const int v0 = std::max(0, static_cast<int>(std::floor(head_px.y - c.raised_top_m * my)));
  const int v1 = std::min(depth.rows, static_cast<int>(std::ceil(head_px.y - c.extended_bottom_m * my)) + 1);
  for (int v = v0; v < v1; v += step) {
    const float y = (head_px.y - static_cast<float>(v)) / my;  // up from the head centre
    const bool raised_row = y >= c.raised_bottom_m && y < c.raised_top_m;
    const bool extended_row = y >= c.extended_bottom_m && y < c.extended_top_m;
    const bool beside_row = y >= c.beside_bottom_m && y < c.beside_top_m;
    if (!raised_row && !extended_row) continue;
    const float* d = depth.ptr<float>(v);
    const std::uint8_t* l = labels.ptr<std::uint8_t>(v);
    const std::uint8_t* f = foreground.ptr<std::uint8_t>(v);
    for (int u = u0; u < u1; u += step) {
      const float x = (static_cast<float>(u) - head_px.x) / mx;  // + the image's right: the person's left
      const auto side = static_cast<std::size_t>(x >= 0 ? 0 : 1);
      const float ax = std::abs(x);
      if (raised_row && ax >= c.raised_inner_m && ax < c.raised_outer_m) {
        const int col = static_cast<int>((ax - c.raised_inner_m) / c.cell_m);
        const int row = static_cast<int>((y - c.raised_bottom_m) / c.cell_m);
        const auto k = static_cast<std::size_t>(row * raised_cols_ + col);
        ++raised_n_[side][k];
        // The fill takes in whoever stands close behind at a fitting depth.
        // Foreground nobody claimed is not counted, even without depth: in a
        // group it is mostly the people the tracker does not follow.
        if (l[u] == label && std::abs(d[u] - zt) <= arm_tolerance) ++raised_hit_[side][k];
      } else if (extended_row && ax < c.extended_half_width_m) {
        const int col = static_cast<int>(ax / c.cell_m);
        const int row = static_cast<int>((y - c.extended_bottom_m) / c.cell_m);
        const auto k = static_cast<std::size_t>(row * extended_cols_ + col);
        ++extended_n_[side][k];
        // An arm held forward may leave the fill's depth band: count the
        // unclaimed foreground too, never another person's pixels.
        const bool body = l[u] == label || (l[u] == 0 && f[u] != 0);
        const float ahead = zt - d[u];
        if (body && std::isfinite(d[u]) && ahead >= ahead_min && ahead <= ahead_max) {
          ++extended_hit_[side][k];
          m.side[side].extended_area_m2 += sample_area;
        }
      } else if (beside_row && ax >= c.extended_half_width_m && ax < c.raised_outer_m) {
        ++beside_n_[side];
        const bool near = std::isfinite(d[u]) && std::abs(d[u] - zt) <= 2 * arm_tolerance;
        if (l[u] == label || (l[u] == 0 && f[u] != 0 && near)) ++beside_hit_[side];
      }
    }
  }
  for (int s = 0; s < 2; ++s) {
    const auto k = static_cast<std::size_t>(s);
    m.side[k].crowded = beside_n_[k] > 0 &&
                        static_cast<float>(beside_hit_[k]) >= c.beside_fill * static_cast<float>(beside_n_[k]);
    if (!m.side[k].crowded) m.side[k].raised = occupied(raised_n_[k], raised_hit_[k], raised_cells(), c.cell_fill);
    m.side[k].blocked = m.side[k].extended_area_m2 > c.front_block_m2;
    if (m.side[k].blocked) m.side[k].extended_area_m2 = 0.f;
    else m.side[k].extended = occupied(extended_n_[k], extended_hit_[k], extended_cells(), c.cell_fill);
  }
  m.valid = true;
  return m;
}

}  // namespace rapport::perception::arms
