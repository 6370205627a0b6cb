#include "rapport/perception/face/face_cue.hpp"

namespace rapport::perception::face {

Status FaceCue::init(const cues::CueSetup& setup) {
  setup_ = setup;
  learning::FaceMethod method{};
  if (!learning::parse_face_method(setup.face_method, method))
    return Status::error("face_method must be cnn or pca_svm, not '" + setup.face_method + "'");
  if (Status s = estimator_.init(setup.models_dir, method, setup.calib.image_size.width); !s) return s;
  for (int s = 0; s < hal::kMaxPeople; ++s) start(s);
  return Status::ok();
}

void FaceCue::start(int slot) noexcept {
  State& s = state_[static_cast<std::size_t>(slot)];
  s.seen = false;
  s.estimate = {};
  s.frontal.reset();
  s.smiling.reset();
}

void FaceCue::process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept {
  State& s = state_[static_cast<std::size_t>(person.slot)];
  const cues::FaceRegion face = cues::face_region(frame, person, setup_.body, setup_.calib);
  s.seen = frame.gray && estimator_.estimate(*frame.gray, face.rect, s.estimate);
  s.frontal.push(face.found ? 1.f : 0.f);
  s.smiling.push(s.seen && face.found && s.estimate.smiling ? 1.f : 0.f);
}

void FaceCue::report(int slot, hal::Person& out) const noexcept {
  const State& s = state_[static_cast<std::size_t>(slot)];
  const learning::FaceResult& pose = s.estimate.pose;
  out.head_pose = s.seen ? static_cast<std::int8_t>(pose.label) : std::int8_t{-1};
  for (int c = 0; c < 3; ++c)
    out.head_pose_prob[c] = s.seen ? static_cast<float>(pose.prob[static_cast<std::size_t>(c)]) : 0.f;
  out.yaw_deg = s.seen ? static_cast<float>(pose.yaw_deg) : 0.f;
  out.pitch_deg = s.seen ? static_cast<float>(pose.pitch_deg) : 0.f;
  out.smile = s.seen ? static_cast<float>(s.estimate.smile) : 0.f;
  out.average_frontal_face = s.frontal.mean();
  out.average_smile = s.smiling.mean();
}

}  // namespace rapport::perception::face
