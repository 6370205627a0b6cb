#include "rapport/perception/smile/smile_cue.hpp"

#include "rapport/perception/learning/builtin_models.hpp"

namespace rapport::perception::smile {

namespace {
constexpr int kSmiling = 1;  // class index, see learning::class_name()
}

Status SmileCue::init(const cues::CueSetup& setup) {
  setup_ = setup;
  auto m = learning::load_face_model(setup.models_dir, kModel);
  if (!m) return m.status();
  if (m.value().task() != learning::FaceTask::Smile) return Status::error(std::string(kModel) + ": not a smile model");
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

void SmileCue::start(int slot) noexcept {
  State& s = state_[static_cast<std::size_t>(slot)];
  s.smile = 0.f;
  s.seen.reset();
}

void SmileCue::process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept {
  State& s = state_[static_cast<std::size_t>(person.slot)];
  const cues::FaceRegion face = cues::face_region(frame, person, setup_.body, setup_.calib);
  bool smiling = false;
  if (frame.gray && cropper_.crop(*frame.gray, face.rect, crop_)) {
    learning::FaceResult r;
    model_->classify(crop_, r);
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
