#include "rapport/perception/people/occlusion_map.hpp"

#include <algorithm>
#include <cmath>

namespace rapport::perception {

Status SilhouetteConfig::validate() const {
  auto ok = [](float v, float hi) { return std::isfinite(v) && v >= 0.f && v <= hi; };
  if (!ok(depth_tolerance_m, 3.f)) return Status::error("depth_tolerance_m must be in [0, 3]");
  if (!ok(disparity_tolerance_px, 16.f)) return Status::error("disparity_tolerance_px must be in [0, 16]");
  if (!ok(reach_side_m, 3.f) || !ok(reach_above_head_m, 3.f) || !ok(reach_below_head_m, 3.f))
    return Status::error("reach distances must be in [0, 3] m");
  return Status::ok();
}

Status OcclusionMap::init(cv::Size size, const SilhouetteConfig& config, const hal::StereoCalibration& calib) {
  if (Status s = config.validate(); !s) return s;
  if (size.width <= 0 || size.height <= 0) return Status::error("occlusion map: empty image size");
  config_ = config;
  fb_ = static_cast<float>(calib.fx * calib.baseline_m);
  fx_ = static_cast<float>(calib.fx);
  fy_ = static_cast<float>(calib.fy);
  labels_.create(size, CV_8UC1);
  labels_.setTo(0);
  queue_.assign(static_cast<std::size_t>(size.area()), 0);
  dirty_ = {};
  count_ = 0;
  return Status::ok();
}

void OcclusionMap::clear() noexcept {
  if (!dirty_.empty()) labels_(dirty_).setTo(0);
  dirty_ = {};
  count_ = 0;
}

float OcclusionMap::tolerance_at(float z) const noexcept {
  return config_.depth_tolerance_m + (fb_ > 0.f ? z * z / fb_ * config_.disparity_tolerance_px : 0.f);
}

float OcclusionMap::non_occluded_ratio(const PersonProjection& p) const noexcept {
  std::int64_t total = 0, free = 0;
  for (const Ellipse* e : {&p.head, &p.torso}) {
    for (Span s : EllipseSpans(*e, labels_.size())) {
      const std::uint8_t* row = labels_.ptr<std::uint8_t>(s.y);
      total += s.x1 - s.x0;
      for (int x = s.x0; x < s.x1; ++x) free += row[x] == 0;
    }
  }
  return total > 0 ? static_cast<float>(free) / static_cast<float>(total) : 0.f;
}

OcclusionMap::Visibility OcclusionMap::visibility(const PersonProjection& p, const cv::Mat& depth) const noexcept {
  const bool with_depth = depth.type() == CV_32FC1 && depth.size() == labels_.size() && p.depth_m > 0.f && fb_ > 0.f;
  // In front: kFrontDisparityPx more disparity than the person's, and at
  // least kFrontMinM nearer (so near people's own bodies are not in front).
  constexpr float kFrontDisparityPx = 1.5f, kFrontMinM = 0.2f;
  const float nearer = with_depth ? std::min(fb_ / (fb_ / p.depth_m + kFrontDisparityPx), p.depth_m - kFrontMinM) : 0.f;
  std::int64_t total = 0, unclaimed = 0, unhidden = 0;
  for (const Ellipse* e : {&p.head, &p.torso}) {
    for (Span s : EllipseSpans(*e, labels_.size())) {
      const std::uint8_t* row = labels_.ptr<std::uint8_t>(s.y);
      const float* d = with_depth ? depth.ptr<float>(s.y) : nullptr;
      total += s.x1 - s.x0;
      for (int x = s.x0; x < s.x1; ++x) {
        if (row[x] != 0) continue;
        ++unclaimed;
        // NaN (no depth) compares false: not in front.
        unhidden += d && d[x] < nearer ? 0 : 1;
      }
    }
  }
  if (total == 0) return {};
  const auto t = static_cast<float>(total);
  return {static_cast<float>(unclaimed) / t, static_cast<float>(unhidden) / t};
}

Silhouette OcclusionMap::draw(std::uint8_t label, const PersonProjection& p, const cv::Mat& foreground,
                              const cv::Mat& depth) noexcept {
  Silhouette out;
  out.label = label;
  out.depth_m = p.depth_m;
  const cv::Size size = labels_.size();
  if (label == 0 || label > kMaxLabels || count_ >= drawn_.size() || !(p.depth_m > 0.f) ||
      foreground.type() != CV_8UC1 || depth.type() != CV_32FC1 || foreground.size() != size || depth.size() != size ||
      !foreground.isContinuous() || !depth.isContinuous())
    return out;
  for (std::size_t i = 0; i < count_; ++i)
    if (drawn_[i].label == label) return out;

  const float z = p.depth_m, tol = tolerance_at(z);
  const float side = config_.reach_side_m * fx_ / z;
  const cv::Point2f h = p.head.centre;
  const cv::Rect reach = cv::Rect(cv::Point(static_cast<int>(std::floor(h.x - side)),
                                            static_cast<int>(std::floor(h.y - config_.reach_above_head_m * fy_ / z))),
                                  cv::Point(static_cast<int>(std::ceil(h.x + side)) + 1,
                                            static_cast<int>(std::ceil(h.y + config_.reach_below_head_m * fy_ / z)) +
                                                1)) &
                         cv::Rect(0, 0, size.width, size.height);
  if (reach.empty()) return out;

  const std::uint8_t* fg = foreground.ptr<std::uint8_t>();
  const float* d = depth.ptr<float>();
  std::uint8_t* lab = labels_.data;
  const int w = size.width;
  std::size_t head = 0, tail = 0;
  int x0 = size.width, y0 = size.height, x1 = -1, y1 = -1;
  // NaN depth fails the comparison: unmatched pixels never join a silhouette,
  // since nothing says they are at the person's depth.
  const auto fits = [&](int idx) { return fg[idx] != 0 && lab[idx] == 0 && std::fabs(d[idx] - z) <= tol; };
  const auto claim = [&](int idx) {
    lab[idx] = label;
    queue_[tail++] = idx;
  };
  // Seeds: the projection itself, so a silhouette survives holes in the
  // foreground or the disparity at the face centre.
  for (const Ellipse* e : {&p.head, &p.torso})
    for (Span s : EllipseSpans(*e, size))
      for (int x = std::max(s.x0, reach.x); x < std::min(s.x1, reach.x + reach.width); ++x) {
        if (s.y < reach.y || s.y >= reach.y + reach.height) continue;
        const int idx = s.y * w + x;
        if (fits(idx)) claim(idx);
      }
  const int rx0 = reach.x, rx1 = reach.x + reach.width - 1, ry0 = reach.y, ry1 = reach.y + reach.height - 1;
  while (head < tail) {
    const int idx = queue_[head++];
    // Every claimed pixel is popped once: the bounds are taken here.
    const int y = idx / w, x = idx - y * w;
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
    // 8-connected: thin limbs meet the body at a corner as often as an edge.
    const bool left = x > rx0, right = x < rx1;
    if (left && fits(idx - 1)) claim(idx - 1);
    if (right && fits(idx + 1)) claim(idx + 1);
    if (y > ry0) {
      if (fits(idx - w)) claim(idx - w);
      if (left && fits(idx - w - 1)) claim(idx - w - 1);
      if (right && fits(idx - w + 1)) claim(idx - w + 1);
    }
    if (y < ry1) {
      if (fits(idx + w)) claim(idx + w);
      if (left && fits(idx + w - 1)) claim(idx + w - 1);
      if (right && fits(idx + w + 1)) claim(idx + w + 1);
    }
  }
  out.pixels = static_cast<std::int32_t>(tail);
  if (tail > 0) {
    out.bounds = cv::Rect(cv::Point(x0, y0), cv::Point(x1 + 1, y1 + 1));
    dirty_ = dirty_.empty() ? out.bounds : (dirty_ | out.bounds);
  }
  drawn_[count_++] = out;
  return out;
}

}  // namespace rapport::perception
