// The head-pose cue (thesis Sec. 4.1.1): per person and frame, the face crop
// classified into A (frontal), B (slightly turned) and C (turned away), with
// the class probabilities and the regressed yaw and pitch; and
// AverageFrontalFace (Eq. 5.1-5.2), the fraction of the last 10 frames in
// which the face detector found the person's face.
#pragma once

#include <array>

#include "rapport/perception/cues/cue.hpp"
#include "rapport/perception/cues/face_region.hpp"
#include "rapport/perception/learning/builtin_models.hpp"

namespace rapport::perception::head_pose {

class HeadPoseCue final : public cues::Cue {
 public:
  // The model directory under CueSetup::models_dir ("" the built-in models).
  static constexpr const char* kModel = "pose";

  Status init(const cues::CueSetup& setup) override;
  void start(int slot) noexcept override;
  void process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept override;
  void report(int slot, hal::Person& out) const noexcept override;

 private:
  struct State {
    bool seen = false;  // the last processed frame gave a crop
    learning::FaceResult result{};
    cues::WindowAverage<cues::kFaceWindowFrames> frontal;
  };
  cues::CueSetup setup_;
  learning::FaceClassifier classifier_;
  std::array<State, hal::kMaxPeople> state_{};
};

}  // namespace rapport::perception::head_pose
