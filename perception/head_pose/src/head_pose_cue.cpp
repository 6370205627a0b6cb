#include "rapport/perception/head_pose/head_pose_cue.hpp"

#include "rapport/perception/learning/builtin_models.hpp"

namespace rapport::perception::head_pose {

Status HeadPoseCue::init(const cues::CueSetup& setup) {
  setup_ = setup;
  auto m = learning::load_face_model(setup.models_dir, kModel);
  if (!m) return m.status();
  if (m.value().task() != learning::FaceTask::Pose) return Status::error(std::string(kModel) + ": not a pose model");
  model_.emplace(std::move(m.value()));
  if (Status s = cropper_.init(model_->crop(), setup.calib.image_size.width); !s) return s;
  crop_.assign(static_cast<std::size_t>(model_->crop().values()), 0.f);
  // One classification now touches every support vector, so the first
  // person's is not slowed by page faults.
  learning::FaceResult warm;
  model_->classify(crop_, warm);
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
  s.seen = frame.gray && cropper_.crop(*frame.gray, face.rect, crop_);
  if (s.seen) model_->classify(crop_, s.result);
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
