// rapport-eval cues, the arms: each published person matched to an in-view
// truth person (person_at) between kArmsNear and kArmsFar, arm by arm (the
// person's own left and right), the published state against the truth's:
// down, raised, extended, and the truth's waving as moving. An arm counts
// only where the camera sees it (arm_in_view: not beyond the image's edge).
#pragma once

#include <array>
#include <cstdint>

#include <nlohmann/json.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/person.hpp"
#include "rapport/hal/stereo_frame.hpp"

namespace rapport::eval {

// The band for the arm-state figure, metres.
inline constexpr float kArmsNear = 1.5f, kArmsFar = 4.5f;
// At least this much of the person visible, for the unoccluded figure.
inline constexpr float kArmsUnoccluded = 0.9f;

struct ArmsCounts {
  std::int64_t arms = 0, right = 0;                        // arm-frames in the band
  std::int64_t unoccluded = 0, unoccluded_right = 0;       // of them, the person mostly visible
  std::array<std::array<std::int64_t, 4>, 4> confusion{};  // [truth][published], hal::ArmPose order

  void add(const ArmsCounts& o);
};

void score_arms(const hal::People& people, const hal::FrameTruth& truth, const hal::StereoCalibration& calib,
                ArmsCounts& c);

// arm_state_accuracy, arm_state_accuracy_unoccluded, arm_frames, arm_confusion.
void add_json(const ArmsCounts& c, nlohmann::ordered_json& j);

}  // namespace rapport::eval
