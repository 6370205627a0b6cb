#include "rapport/perception/head_pose/head_pose_cue.hpp"

namespace rapport::perception::head_pose {

Status HeadPoseCue::init(const cues::CueSetup& setup) {
  setup_ = setup;
  if (Status s = classifier_.init(setup.models_dir, kModel, learning::FaceTask::Pose, setup.calib.image_size.width); !s)
    return s;
  for (int s = 0; s < hal::kMaxPeople; ++s) start(s);
  return Status::ok();
}

void HeadPoseCue::start(int slot) noexcept {
  State& s = state_[static_cast<std::size_t>(slot)];
  s.seen = false;
  s.result = {};
  s.frontal.reset();
}

void HeadPoseCue::process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept {
  State& s = state_[static_cast<std::size_t>(person.slot)];
  const cues::FaceRegion face = cues::face_region(frame, person, setup_.body, setup_.calib);
  s.frontal.push(face.found ? 1.f : 0.f);
  s.seen = frame.gray && classifier_.classify(*frame.gray, face.rect, s.result);
}

void HeadPoseCue::report(int slot, hal::Person& out) const noexcept {
  const State& s = state_[static_cast<std::size_t>(slot)];
  out.head_pose = s.seen ? static_cast<std::int8_t>(s.result.label) : std::int8_t{-1};
  for (int c = 0; c < 3; ++c)
    out.head_pose_prob[c] = s.seen ? static_cast<float>(s.result.prob[static_cast<std::size_t>(c)]) : 0.f;
  out.yaw_deg = s.seen ? static_cast<float>(s.result.yaw_deg) : 0.f;
  out.pitch_deg = s.seen ? static_cast<float>(s.result.pitch_deg) : 0.f;
  out.average_frontal_face = s.frontal.mean();
}

}  // namespace rapport::perception::head_pose
