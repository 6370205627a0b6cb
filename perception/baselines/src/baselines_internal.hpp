// Shared by the baseline trackers' sources; not installed.
#pragma once

#include <algorithm>
#include <memory>

#include <opencv2/core.hpp>

#include "rapport/perception/baselines/baseline_tracker.hpp"

namespace rapport::perception::baselines {

// Where the head centre sits relative to a tracker's rectangle, fixed at
// start: the offset scales with the rectangle's width, so a tracker that
// grows its box as the person nears still points at the head centre.
struct HeadAnchor {
  cv::Point2f offset{};  // head_px - rectangle centre at start
  float width = 1.f;     // rectangle width at start

  static HeadAnchor between(const cv::Rect& rect, cv::Point2f head_px) noexcept {
    return {head_px - centre(rect), static_cast<float>(std::max(1, rect.width))};
  }
  cv::Point2f head(const cv::Rect& rect) const noexcept {
    return centre(rect) + offset * (static_cast<float>(rect.width) / width);
  }
  static cv::Point2f centre(const cv::Rect& r) noexcept {
    return {static_cast<float>(r.x) + 0.5f * static_cast<float>(r.width),
            static_cast<float>(r.y) + 0.5f * static_cast<float>(r.height)};
  }
};

// True when `m` is a non-empty image of `type` (and of `size` if given).
inline bool image_ok(const cv::Mat* m, int type, cv::Size size = {}) noexcept {
  return m != nullptr && !m->empty() && m->type() == type && m->dims == 2 && (size.area() == 0 || m->size() == size);
}

std::unique_ptr<BaselineTracker> make_nummiaro(const NummiaroConfig& config);
std::unique_ptr<BaselineTracker> make_camshift(const CamShiftConfig& config);
std::unique_ptr<BaselineTracker> make_csrt();
std::unique_ptr<BaselineTracker> make_kcf();

}  // namespace rapport::perception::baselines
