// The head found from the person's depth silhouette: where the FLPF's
// particles leave the head's position loose (a face turned away, a partly
// hidden person), the top of the silhouette at the person's depth still pins
// it. Internal to perception/tracking.
#pragma once

#include <cstdint>
#include <optional>

#include <opencv2/core.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/perception/people/projection.hpp"
#include "rapport/perception/tracking/flpf.hpp"

namespace rapport::perception::detail {

struct SilhouetteHeadConfig {
  float max_dz_m = 0.3f;            // a pixel belongs to the person within this of its depth
  float search_head_widths = 1.5f;  // columns searched either side of the guess
  float min_columns = 0.4f;         // of a head width, with the person in them
  float max_width_heads = 1.5f;     // the head's band of columns at most this wide
  float max_shift_heads = 0.75f;    // the head found at most this far from the guess (per axis)
  float max_blind_heads = 0.5f;     // foreground without depth taken above a column's top, at most
};

// Scans the columns around `guess` (a head centre) from above the head down
// for the first foreground pixel at the person's depth that no nearer person
// claimed, and takes the foreground without depth straight above it too
// (plain hair, the image's top rows); the highest of those tops is the crown,
// the columns whose top lies within a third of a head height of it are the
// head. Returns the head centre (the crown plus half a head height, at the
// head centre's depth; x the mean of the head's columns), or nothing when too
// few columns hold the person. A head the image's top cuts: x from the cut,
// y `cut_row` when the caller knows it (the height the person's head had
// when it was whole: a head does not rise or sink, and at arm's length the
// few columns where the outline re-enters the image are mostly holes and
// hair), else from that outline, else guess.y. Bounded: at most 3 head
// widths x 2.5 head heights of pixels.
std::optional<cv::Point2f> silhouette_head(cv::Point2f guess, float face_depth_m, const FrameInputs& in,
                                           std::uint8_t self, const BodyModel& body,
                                           const hal::StereoCalibration& calib, const SilhouetteHeadConfig& config = {},
                                           std::optional<float> cut_row = std::nullopt) noexcept;

}  // namespace rapport::perception::detail
