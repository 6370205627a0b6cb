// The scores as cues, after the cues they read (cue_table.cpp):
//   interest (Sec. 4.1): Attention = HP of the face cue's head-pose class
//     (Eq. 4.1-4.2), the distance and the bearing into Interest.fcl;
//   human_response (chapter 5): AverageFrontalFace, AverageSmile, AI and
//     AmountNonOccluded (1 - the tracker's occluded fraction, Eq. 5.3) into
//     FLFS1 and FLFS2, blended by distance through SLFS (Eq. 5.7).
// Both read the published person that the cues before them filled in.
#pragma once

#include <array>

#include "rapport/perception/cues/cue.hpp"
#include "rapport/perception/scores/score_systems.hpp"

namespace rapport::perception::scores {

class InterestCue final : public cues::Cue {
 public:
  Status init(const cues::CueSetup& setup) override;
  void start(int slot) noexcept override;
  void process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept override;
  void report(int slot, hal::Person& out) const noexcept override;

 private:
  struct State {
    Smoothed attention;
    double interest = 0;
  };
  double alpha_ = 0;
  ScoreSystems systems_;
  std::array<State, hal::kMaxPeople> state_{};
};

class HumanResponseCue final : public cues::Cue {
 public:
  Status init(const cues::CueSetup& setup) override;
  void start(int slot) noexcept override;
  void process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept override;
  void report(int slot, hal::Person& out) const noexcept override;

 private:
  ScoreSystems systems_;
  std::array<Response, hal::kMaxPeople> state_{};
};

}  // namespace rapport::perception::scores
