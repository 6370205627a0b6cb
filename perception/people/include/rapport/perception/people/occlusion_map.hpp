// The occlusion map (thesis Sec. 3.2.1): people are drawn nearest first, each
// as the silhouette a flood fill over the foreground and depth grows from their
// projection, so everyone farther knows which of their pixels are hidden.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/perception/people/projection.hpp"

namespace rapport::perception {

struct SilhouetteConfig {
  // A pixel joins a person when its depth is within depth_tolerance_m plus the
  // stereo error of disparity_tolerance_px at the person's depth (Z^2/(f b) per
  // pixel): a body is ~0.3 m deep and an extended arm reaches 0.55 m forward.
  float depth_tolerance_m = 0.45f;
  float disparity_tolerance_px = 1.0f;
  // The fill stays inside a box around the head: arms reach sideways and up.
  float reach_side_m = 0.85f;
  float reach_above_head_m = 0.55f;
  float reach_below_head_m = 1.30f;

  Status validate() const;
};

struct Silhouette {
  std::uint8_t label = 0;   // value in labels()
  float depth_m = 0.f;      // the depth the fill followed
  cv::Rect bounds{};        // of the pixels filled
  std::int32_t pixels = 0;  // filled (newly claimed) pixels
};

class OcclusionMap {
 public:
  // Silhouettes one frame can hold: the tracked people and the new faces
  // accepted after them (labels 1..kMaxLabels).
  static constexpr int kMaxLabels = 16;

  Status init(cv::Size size, const SilhouetteConfig& config, const hal::StereoCalibration& calib);
  // Starts a frame: nobody drawn. Clears only what the last frame touched.
  void clear() noexcept;

  // Fraction of the projection's in-image pixels nobody nearer has claimed;
  // 0 when the projection lies outside the image.
  float non_occluded_ratio(const PersonProjection& p) const noexcept;
  // Both, in one pass over the projection: `unclaimed`, non_occluded_ratio();
  // `unhidden`, AmountNonOccluded (thesis Eq. 5.3): also a pixel clearly
  // nearer than the person (1.5 px more disparity, and 0.2 m) hides them,
  // whoever it is, since a passer-by the tracker does not follow stands in
  // front too. A pixel without depth hides nothing.
  struct Visibility {
    float unclaimed = 0.f, unhidden = 0.f;
  };
  Visibility visibility(const PersonProjection& p, const cv::Mat& depth) const noexcept;

  // Draws a person: seeds with every foreground pixel of the projection whose
  // depth fits, grows 8-connected over foreground pixels of fitting depth
  // that nobody has claimed yet. Bounded by the reach box. `label` must be in
  // 1..kMaxLabels and unused this frame; returns the silhouette (pixels = 0 if
  // nothing fitted or the label is invalid).
  Silhouette draw(std::uint8_t label, const PersonProjection& p, const cv::Mat& foreground,
                  const cv::Mat& depth) noexcept;

  // CV_8UC1: 0 = nobody, otherwise the label of the person drawn there.
  const cv::Mat& labels() const noexcept { return labels_; }
  std::span<const Silhouette> silhouettes() const noexcept { return {drawn_.data(), count_}; }
  float tolerance_at(float depth_m) const noexcept;

 private:
  SilhouetteConfig config_;
  float fb_ = 0.f, fx_ = 0.f, fy_ = 0.f;
  cv::Mat labels_;
  std::vector<std::int32_t> queue_;  // sized w*h at init: the fill never allocates
  cv::Rect dirty_{};
  std::array<Silhouette, kMaxLabels> drawn_{};
  std::size_t count_ = 0;
};

}  // namespace rapport::perception
