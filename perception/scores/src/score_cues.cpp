#include "rapport/perception/scores/score_cues.hpp"

#include <cmath>

namespace rapport::perception::scores {

namespace {

// A value for the published person: a score the engine could not compute
// (a NaN input) is published as 0, never as NaN.
float published(double v) noexcept { return std::isfinite(v) ? static_cast<float>(v) : 0.f; }

}  // namespace

Status InterestCue::init(const cues::CueSetup& setup) {
  alpha_ = setup.smoothing.attention_alpha;
  if (Status s = systems_.init(setup.fuzzy_dir); !s) return s;
  for (int s = 0; s < hal::kMaxPeople; ++s) start(s);
  return Status::ok();
}

void InterestCue::start(int slot) noexcept {
  State& s = state_[static_cast<std::size_t>(slot)];
  s.attention.reset();
  s.interest = 0;
}

void InterestCue::process(const cues::CueFrame&, const cues::CuePerson& person) noexcept {
  State& s = state_[static_cast<std::size_t>(person.slot)];
  const hal::Person& p = *person.out;
  const double hp = s.attention.update(svm_out(p.head_pose), alpha_);
  s.interest = systems_.interest(hp, static_cast<double>(p.distance_m), static_cast<double>(p.angle_deg));
}

void InterestCue::report(int slot, hal::Person& out) const noexcept {
  const State& s = state_[static_cast<std::size_t>(slot)];
  out.attention = published(s.attention.value());
  out.interest = published(s.interest);
}

Status HumanResponseCue::init(const cues::CueSetup& setup) {
  if (Status s = systems_.init(setup.fuzzy_dir); !s) return s;
  for (int s = 0; s < hal::kMaxPeople; ++s) start(s);
  return Status::ok();
}

void HumanResponseCue::start(int slot) noexcept { state_[static_cast<std::size_t>(slot)] = {}; }

void HumanResponseCue::process(const cues::CueFrame&, const cues::CuePerson& person) noexcept {
  const hal::Person& p = *person.out;
  ResponseInputs in;
  in.frontal = static_cast<double>(p.average_frontal_face);
  in.smile = static_cast<double>(p.average_smile);
  in.arms = static_cast<double>(p.arms_information);
  in.non_occluded = 1.0 - static_cast<double>(p.occluded_fraction);
  in.distance_m = static_cast<double>(p.distance_m);
  state_[static_cast<std::size_t>(person.slot)] = systems_.human_response(in);
}

void HumanResponseCue::report(int slot, hal::Person& out) const noexcept {
  out.human_response = published(state_[static_cast<std::size_t>(slot)].hr);
}

}  // namespace rapport::perception::scores
