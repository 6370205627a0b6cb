// The oracle of the scores: what interest and HR would be if every cue were
// right. It feeds the synthetic truth's cues to the same rule bases, the same
// smoothing and the same blending as the score cues (perception/scores), so
// the difference from the published scores is the cues' error alone:
//   Attention: the truth's head-pose class as the camera sees it (seen_pose);
//   AverageFrontalFace: the face the detector should find (FaceTruth::expected),
//     AverageSmile: a smile on such a face, both over the thesis' 10 frames;
//   AI: RAP and RAM of the truth's arms (raised, extended, waving = a moving
//     raised arm), smoothed by arms_delta;
//   AmountNonOccluded: the truth's visible fraction; distance and bearing of
//     the truth's head.
// A person's history starts when they come into view, as a track does.
#pragma once

#include <array>
#include <string>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/stereo_frame.hpp"
#include "rapport/perception/cues/cue.hpp"
#include "rapport/perception/cues/face_region.hpp"
#include "rapport/perception/scores/score_systems.hpp"

namespace rapport::eval {

struct OracleScores {
  bool valid = false;  // the person is in view
  double attention = 0, arms = 0, interest = 0;
  perception::scores::Response response{};
};

class ScoreOracle {
 public:
  Status init(const std::string& fuzzy_dir, const perception::cues::Smoothing& smoothing);
  // One frame: every truth person's cues and scores.
  void update(const hal::FrameTruth& truth, const hal::StereoCalibration& calib);
  // By index into FrameTruth::people.
  const OracleScores& at(int person) const { return people_[static_cast<std::size_t>(person)].scores; }

 private:
  struct State {
    bool in_view = false;
    perception::scores::Smoothed attention, arms;
    perception::cues::WindowAverage<perception::cues::kFaceWindowFrames> frontal, smile;
    OracleScores scores;
  };
  perception::scores::ScoreSystems systems_;
  perception::cues::Smoothing smoothing_;
  std::array<State, hal::kMaxTruthPeople> people_{};
};

}  // namespace rapport::eval
