// Engagement, beyond the thesis: the REP-155 / ROS4HRI engagement level of
// each person from their continuous interest (Sec. 4.1), so that a robot
// written against ROS4HRI reads rapport's people the way it reads its own.
//
// As ROS4HRI's hri_engagement does, each frame votes +1 (engaged: interest
// at least kHighInterest, Interest.fcl's High) or -1, and the level moves on
// the mean v of the votes over the last kEngagementWindowFrames (v in
// [-1, 1]).
// Every way back has its own threshold, so a v hovering near one never
// flickers the level:
//   UNKNOWN      -> DISENGAGED   once the window is half full
//   DISENGAGED   -> ENGAGING     v > 0
//   ENGAGING     -> ENGAGED      v > 0.5;   -> DISENGAGED  v < -0.5
//   ENGAGED      -> DISENGAGING  v < 0.25
//   DISENGAGING  -> ENGAGED      v > 0.5;   -> DISENGAGED  v < -0.25
#pragma once

#include <array>
#include <cstdint>

#include "rapport/perception/cues/cue.hpp"

namespace rapport::perception::engagement {

// In frames, as the thesis counts its windows: 1 s at its 15 fps.
inline constexpr int kEngagementWindowFrames = 15;
inline constexpr int kMaxVotes = 64;

struct Thresholds {
  double engaging = 0.0, engaged = 0.5;      // rising
  double disengaging = 0.25;                 // ENGAGED falling
  double back_to_disengaged = -0.5;          // from ENGAGING
  double disengaging_to_disengaged = -0.25;  // from DISENGAGING
};

// One person's level: the window of votes and the state.
class EngagementLevel {
 public:
  void set_window(int frames) noexcept { capacity_ = frames < 1 ? 1 : (frames > kMaxVotes ? kMaxVotes : frames); }
  void reset() noexcept;
  hal::Engagement update(bool engaged, const Thresholds& t = {}) noexcept;
  hal::Engagement level() const noexcept { return level_; }
  double value() const noexcept { return count_ > 0 ? static_cast<double>(sum_) / count_ : 0.0; }

 private:
  std::array<std::int8_t, kMaxVotes> votes_{};
  int capacity_ = 15, count_ = 0, next_ = 0, sum_ = 0;
  hal::Engagement level_ = hal::Engagement::Unknown;
};

class EngagementCue final : public cues::Cue {
 public:
  Status init(const cues::CueSetup& setup) override;
  void start(int slot) noexcept override;
  void process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept override;
  void report(int slot, hal::Person& out) const noexcept override;

 private:
  std::array<EngagementLevel, hal::kMaxPeople> state_{};
};

}  // namespace rapport::perception::engagement
