// rapport-eval cues, head nod/shake (issue 14): the head-motion cue's
// published gesture against the synthetic truth's motion, per episode and
// per minute of still head.
//
// An episode is a maximal run of frames in which a truth person nods (or
// shakes). It is scored when the person is matched (person_at) to a
// published person in at least half of the episode's first second, and
// detected when, within that second, a matched person publishes that gesture
// (Nodding for a nod, Shaking for a shake). A false alarm is a matched
// person's published gesture turning Nodding or Shaking (from anything
// else) on a frame whose truth is no motion; the time base is the matched
// person-frames with no motion.
#pragma once

#include <array>
#include <cstdint>

#include <nlohmann/json.hpp>

#include "rapport/hal/person.hpp"
#include "rapport/hal/stereo_frame.hpp"

namespace rapport::eval {

// The window for a gesture to be detected in, from its start.
inline constexpr double kGestureWindowS = 1.0;

struct HeadMotionCounts {
  std::int64_t nod_episodes = 0, nod_detected = 0;
  std::int64_t shake_episodes = 0, shake_detected = 0;
  std::int64_t false_alarms = 0;
  double still_s = 0;  // matched person-time with no truth motion

  void add(const HeadMotionCounts& o) noexcept;
  double nod_recall() const noexcept;
  double shake_recall() const noexcept;
  double false_alarms_per_min() const noexcept;
};

// Feeds one frame at a time; counts() closes the open episodes.
class HeadMotionScorer {
 public:
  explicit HeadMotionScorer(double fps) noexcept : fps_(fps) {}
  void update(const hal::People& people, const hal::FrameTruth& truth);
  HeadMotionCounts counts();

 private:
  struct Episode {
    hal::HeadMotion motion = hal::HeadMotion::None;
    int frames = 0;         // since its start
    int matched = 0;        // of them within the window
    bool detected = false;  // within the window
  };
  void close(Episode& e);
  double fps_;
  HeadMotionCounts c_;
  std::array<Episode, hal::kMaxTruthPeople> episode_{};
  std::array<std::int8_t, hal::kMaxTruthPeople> last_{};  // the published gesture last frame
  bool started_ = false;
};

// The JSON keys, into a scenario's (or the overall) object.
void head_motion_json(const HeadMotionCounts& c, nlohmann::ordered_json& j);
// The table columns, after the rest of a row; each ends the line.
void print_head_motion_header();
void print_head_motion_columns(const HeadMotionCounts& c);

}  // namespace rapport::eval
