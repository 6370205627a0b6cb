#include "rapport/perception/smile/smile_cue.hpp"

namespace rapport::perception::smile {

namespace {
constexpr int kSmiling = 1;  // class index, see learning::class_name()
}

Status SmileCue::init(const cues::CueSetup& setup) {
  setup_ = setup;
  if (Status s = classifier_.init(setup.models_dir, kModel, learning::FaceTask::Smile, setup.calib.image_size.width);
      !s)
    return s;
  for (int s = 0; s < hal::kMaxPeople; ++s) start(s);
  return Status::ok();
}

void SmileCue::start(int slot) noexcept {
  State& s = state_[static_cast<std::size_t>(slot)];
  s.smile = 0.f;
  s.seen.reset();
}

void SmileCue::process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept {
  State& s = state_[static_cast<std::size_t>(person.slot)];
  const cues::FaceRegion face = cues::face_region(frame, person, setup_.body, setup_.calib);
  bool smiling = false;
  learning::FaceResult r;
  if (frame.gray && classifier_.classify(*frame.gray, face.rect, r)) {
    s.smile = static_cast<float>(r.prob[kSmiling]);
    smiling = face.found && r.label == kSmiling;
  } else {
    s.smile = 0.f;
  }
  s.seen.push(smiling ? 1.f : 0.f);
}

void SmileCue::report(int slot, hal::Person& out) const noexcept {
  const State& s = state_[static_cast<std::size_t>(slot)];
  out.smile = s.smile;
  out.average_smile = s.seen.mean();
}

}  // namespace rapport::perception::smile
