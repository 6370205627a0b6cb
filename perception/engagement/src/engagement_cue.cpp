#include "rapport/perception/engagement/engagement_cue.hpp"

namespace rapport::perception::engagement {

void EngagementLevel::reset() noexcept {
  count_ = next_ = sum_ = 0;
  level_ = hal::Engagement::Unknown;
}

hal::Engagement EngagementLevel::update(bool engaged, const Thresholds& t) noexcept {
  const std::int8_t vote = engaged ? 1 : -1;
  if (count_ == capacity_) sum_ -= votes_[static_cast<std::size_t>(next_)];
  else ++count_;
  votes_[static_cast<std::size_t>(next_)] = vote;
  sum_ += vote;
  next_ = (next_ + 1) % capacity_;
  const double v = value();
  using E = hal::Engagement;
  switch (level_) {
    case E::Unknown:
      if (2 * count_ >= capacity_) level_ = E::Disengaged;
      break;
    case E::Disengaged:
      if (v > t.engaging) level_ = E::Engaging;
      break;
    case E::Engaging:
      if (v > t.engaged) level_ = E::Engaged;
      else if (v < t.back_to_disengaged) level_ = E::Disengaged;
      break;
    case E::Engaged:
      if (v < t.disengaging) level_ = E::Disengaging;
      break;
    case E::Disengaging:
      if (v > t.engaged) level_ = E::Engaged;
      else if (v < t.disengaging_to_disengaged) level_ = E::Disengaged;
      break;
  }
  return level_;
}

Status EngagementCue::init(const cues::CueSetup&) {
  for (EngagementLevel& s : state_) s.set_window(kEngagementWindowFrames);
  for (int s = 0; s < hal::kMaxPeople; ++s) start(s);
  return Status::ok();
}

void EngagementCue::start(int slot) noexcept { state_[static_cast<std::size_t>(slot)].reset(); }

void EngagementCue::process(const cues::CueFrame&, const cues::CuePerson& person) noexcept {
  state_[static_cast<std::size_t>(person.slot)].update(static_cast<double>(person.out->interest) >=
                                                       cues::kHighInterest);
}

void EngagementCue::report(int slot, hal::Person& out) const noexcept {
  const EngagementLevel& s = state_[static_cast<std::size_t>(slot)];
  out.engagement = s.level();
  out.engagement_value = static_cast<float>(s.value());
}

}  // namespace rapport::perception::engagement
