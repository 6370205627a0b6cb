// What the face cues (head pose, smile) share: where a person's face is this
// frame, and the thesis' 10-frame averages over per-frame observations.
#pragma once

#include <array>
#include <cstddef>

#include <opencv2/core/types.hpp>

#include "rapport/perception/cues/cue.hpp"

namespace rapport::perception::cues {

struct FaceRegion {
  cv::Rect2f rect{};                  // brow to chin, reference image pixels
  const FaceReport* found = nullptr;  // the detector's face, when it found this person's
};

// The face of `person`: the detector's face at the person when it found one
// this frame (its head centre within half a face width of the track's), else
// the face where the tracker puts the head. Both are face_from_head() boxes,
// the synthetic truth's convention and the one the models are trained on.
FaceRegion face_region(const CueFrame& frame, const CuePerson& person, const BodyModel& body,
                       const hal::StereoCalibration& calib) noexcept;

// The mean of the last N per-frame values, missing frames counted as 0: the
// thesis divides by k = 10 from the first frame on (Eq. 5.2, 5.6).
template <std::size_t N>
class WindowAverage {
 public:
  void reset() noexcept {
    values_.fill(0.f);
    next_ = 0;
  }
  void push(float v) noexcept {
    values_[next_] = v;
    next_ = (next_ + 1) % N;
  }
  float mean() const noexcept {
    float s = 0.f;
    for (float v : values_) s += v;
    return s / static_cast<float>(N);
  }

 private:
  std::array<float, N> values_{};
  std::size_t next_ = 0;
};

// The thesis' window: the current and the 9 previous frames.
inline constexpr std::size_t kFaceWindowFrames = 10;

}  // namespace rapport::perception::cues
