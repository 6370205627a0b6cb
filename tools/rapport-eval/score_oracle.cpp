#include "score_oracle.hpp"

#include <cmath>

#include "rapport/perception/learning/face_model.hpp"
#include "truth.hpp"

namespace rapport::eval {

namespace perc = rapport::perception;

Status ScoreOracle::init(const std::string& fuzzy_dir, const perc::cues::Smoothing& smoothing) {
  smoothing_ = smoothing;
  return systems_.init(fuzzy_dir);
}

namespace {

perc::scores::ArmCounts arm_counts(const hal::PersonTruth& t) {
  perc::scores::ArmCounts a;
  for (const hal::ArmState s : {t.left_arm, t.right_arm}) {
    a.raised += s == hal::ArmState::Raised ? 1 : 0;
    a.extended += s == hal::ArmState::Extended ? 1 : 0;
    a.moving_raised += s == hal::ArmState::Waving ? 1 : 0;
  }
  return a;
}

}  // namespace

void ScoreOracle::update(const hal::FrameTruth& truth, const hal::StereoCalibration& calib) {
  std::array<bool, hal::kMaxTruthPeople> expected{};
  for (const FaceTruth& f : faces_in(truth, calib)) expected[static_cast<std::size_t>(f.person)] = f.expected();
  for (std::size_t i = 0; i < people_.size(); ++i) {
    State& s = people_[i];
    const bool in_view = static_cast<int>(i) < truth.count && truth.people[i].in_view;
    if (!in_view) {
      s.in_view = false;
      s.scores = {};
      continue;
    }
    if (!s.in_view) {  // came into view: a new history, as a new track's
      s.in_view = true;
      s.attention.reset();
      s.arms.reset();
      s.frontal.reset();
      s.smile.reset();
    }
    const hal::PersonTruth& t = truth.people[i];
    const SeenPose seen = seen_pose(t);
    const double hp = s.attention.update(
        perc::scores::svm_out(perc::learning::pose_class(seen.yaw_deg, seen.pitch_deg)), smoothing_.attention_alpha);
    s.frontal.push(expected[i] ? 1.f : 0.f);
    s.smile.push(expected[i] && t.smile ? 1.f : 0.f);
    const double ai = s.arms.update(systems_.arms_fuzzy(arm_counts(t)), smoothing_.arms_delta);
    const double x = static_cast<double>(t.head_m[0]), z = static_cast<double>(t.head_m[2]);
    const double distance = static_cast<double>(t.distance_m);
    OracleScores& o = s.scores;
    o.valid = true;
    o.attention = hp;
    o.arms = ai;
    o.interest = systems_.interest(hp, distance, std::atan2(x, z) * (180.0 / 3.14159265358979323846));
    o.response = systems_.human_response({static_cast<double>(s.frontal.mean()), static_cast<double>(s.smile.mean()),
                                          ai, static_cast<double>(t.visible_fraction), distance});
  }
}

}  // namespace rapport::eval
