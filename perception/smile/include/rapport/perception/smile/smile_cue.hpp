// The smile cue (thesis Sec. 5.1.1): per person and frame, the probability
// that the face crop smiles, and AverageSmile (Eq. 5.5-5.6), the fraction of
// the last 10 frames in which a smile was seen on a face the detector found
// (the thesis looks for smiles on detected frontal faces only).
#pragma once

#include <array>

#include "rapport/perception/cues/cue.hpp"
#include "rapport/perception/cues/face_region.hpp"
#include "rapport/perception/learning/builtin_models.hpp"

namespace rapport::perception::smile {

class SmileCue final : public cues::Cue {
 public:
  static constexpr const char* kModel = "smile";

  Status init(const cues::CueSetup& setup) override;
  void start(int slot) noexcept override;
  void process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept override;
  void report(int slot, hal::Person& out) const noexcept override;

 private:
  struct State {
    float smile = 0.f;  // P(smiling) of the last crop
    cues::WindowAverage<cues::kFaceWindowFrames> seen;
  };
  cues::CueSetup setup_;
  learning::FaceClassifier classifier_;
  std::array<State, hal::kMaxPeople> state_{};
};

}  // namespace rapport::perception::smile
