// Where a person's arms are this frame (thesis Sec. 4.2.1, 5.1.1): the
// person's silhouette (the occlusion map's flood fill from their projection,
// Sec. 3.2.1) read in two regions per side of the body:
//   raised:   beside the head and above the shoulders (Fig. 4.3b, the upper
//             half of the ellipse around the body);
//   extended: in front of the torso, pixels clearly nearer the camera than
//             the torso's mass centre (Fig. 5.3b).
// Each region is a grid of cells in the body's own metres (lateral from the
// head's centre line, vertical from the head centre, at the person's depth),
// so that a person walking or coming nearer keeps their cells: what moves in
// the grid is the arm. A cell is occupied when enough of its pixels are arm.
#pragma once

#include <array>
#include <bitset>
#include <cstdint>

#include <opencv2/core/mat.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/status.hpp"

namespace rapport::perception::arms {

// The most cells of one region of one side.
inline constexpr int kMaxCells = 128;
using Cells = std::bitset<kMaxCells>;

// Sizes in metres, the body frame: x lateral from the head's centre line,
// y up from the head centre. The defaults fit the BodyModel's person (20 cm
// head, shoulders ~0.2 m below the head centre, arms ~0.6 m).
struct ArmsConfig {
  // Raised: |x| in [inner, outer], y in [bottom, top]. The inner edge clears
  // the head (half-width 0.10 m) and the bottom the chin and shoulders.
  float raised_inner_m = 0.14f, raised_outer_m = 0.78f;
  float raised_bottom_m = -0.12f, raised_top_m = 0.62f;
  // Extended: |x| <= half_width, y in [bottom, top], and nearer than the
  // torso's mass centre by at least max(min_ahead, the stereo error of
  // ahead_disparity_px at that depth), at most max_ahead.
  float extended_half_width_m = 0.40f;
  float extended_bottom_m = -0.95f, extended_top_m = -0.10f;
  float min_ahead_m = 0.15f, max_ahead_m = 0.90f;
  float ahead_disparity_px = 0.6f;
  // More than this much of one side ahead of the torso is no arm (an arm,
  // even held out at a slant, is a strip some 0.1 m wide) but someone
  // passing in front: that side reads no extended arm.
  float front_block_m2 = 0.05f;
  // A raised arm is at the torso's depth, within this plus that stereo error.
  float arm_depth_tolerance_m = 0.3f;
  // Beside the torso, |x| in [extended_half_width, raised_outer], y in
  // [bottom, top]: empty when the arms are the person's, filled when a
  // neighbour stands there, whose head and shoulders would read as a raised
  // arm. A side at least beside_fill full reads no raised arm.
  float beside_bottom_m = -0.85f, beside_top_m = -0.30f;
  float beside_fill = 0.3f;
  // Cell size; a cell is occupied when this fraction of its samples is arm.
  float cell_m = 0.08f;
  float cell_fill = 0.3f;
  // Sampling pitch in the body frame: near people are read sparser, so the
  // work per person is bounded whatever the distance.
  float sample_m = 0.02f;

  Status validate() const;
};

// One side's regions this frame. Side 0 is the person's own left: facing the
// camera, the image's right (+x).
struct SideCells {
  Cells raised, extended;
  bool crowded = false;  // someone beside the torso: no raised arm read
  bool blocked = false;  // someone in front of the torso: no extended arm read
  // The extended arm's pixels in square metres at the torso's depth: seen
  // end on it is a small blob, which cells would cut in pieces.
  float extended_area_m2 = 0.f;
};

struct ArmsMeasurement {
  bool valid = false;       // the person's silhouette was found
  float torso_depth_m = 0;  // the torso's mass centre the extended test used
  std::array<SideCells, 2> side{};
};

class ArmRegions {
 public:
  Status init(const ArmsConfig& config, const hal::StereoCalibration& calib);

  // `labels` is the occlusion map (CV_8UC1) with the person drawn as `label`,
  // `depth` metres (CV_32FC1, NaN unknown), `foreground` CV_8UC1. The head
  // centre pixel and face depth are the track's. Allocation-free.
  ArmsMeasurement measure(const cv::Mat& depth, const cv::Mat& labels, const cv::Mat& foreground, cv::Point2f head_px,
                          float depth_m, std::uint8_t label) noexcept;

  int raised_cells() const noexcept { return raised_cols_ * raised_rows_; }
  int extended_cells() const noexcept { return extended_cols_ * extended_rows_; }
  const ArmsConfig& config() const noexcept { return config_; }

 private:
  // The median depth of the person's torso pixels, or `fallback`.
  float torso_depth(const cv::Mat& depth, const cv::Mat& labels, cv::Point2f head_px, float z, std::uint8_t label,
                    float fallback) noexcept;

  ArmsConfig config_;
  hal::StereoCalibration calib_;
  int raised_cols_ = 0, raised_rows_ = 0, extended_cols_ = 0, extended_rows_ = 0;
  // Per side and cell: samples read, and samples that were arm.
  std::array<std::array<std::uint16_t, kMaxCells>, 2> raised_n_{}, raised_hit_{}, extended_n_{}, extended_hit_{};
  std::array<std::int32_t, 2> beside_n_{}, beside_hit_{};
  static constexpr int kDepthBins = 100;  // 2 cm bins over +-1 m of the track's depth
  std::array<std::int32_t, kDepthBins> histogram_{};
};

}  // namespace rapport::perception::arms
