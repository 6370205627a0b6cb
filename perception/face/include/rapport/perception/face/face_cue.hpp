// The face cue: per person and frame, one crop of the face, estimated by
// [cues] face_method (learning::FaceEstimator):
//   head pose (Sec. 4.1.1): class A (frontal), B (slightly turned) or
//     C (turned away), its probabilities, and the regressed yaw and pitch;
//   smile (Sec. 5.1.1): the probability that the face smiles;
//   AverageFrontalFace (Eq. 5.1-5.2): the fraction of the last 10 frames in
//     which the face detector found the person's face;
//   AverageSmile (Eq. 5.5-5.6): the fraction of them with a smile on a face
//     the detector found (the thesis looks for smiles on frontal faces).
#pragma once

#include <array>

#include "rapport/perception/cues/cue.hpp"
#include "rapport/perception/cues/face_region.hpp"
#include "rapport/perception/learning/face_estimator.hpp"

namespace rapport::perception::face {

class FaceCue final : public cues::Cue {
 public:
  Status init(const cues::CueSetup& setup) override;
  void start(int slot) noexcept override;
  void process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept override;
  void report(int slot, hal::Person& out) const noexcept override;

 private:
  struct State {
    bool seen = false;  // the last processed frame gave a crop
    learning::FaceEstimate estimate{};
    cues::WindowAverage<cues::kFaceWindowFrames> frontal, smiling;
  };
  cues::CueSetup setup_;
  learning::FaceEstimator estimator_;
  std::array<State, hal::kMaxPeople> state_{};
};

}  // namespace rapport::perception::face
