#include "head_motion_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "truth.hpp"

namespace rapport::eval {

namespace {

double ratio(double a, double b) { return b > 0 ? a / b : std::numeric_limits<double>::quiet_NaN(); }

nlohmann::ordered_json num(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(std::round(v * 1000.0) / 1000.0) : nlohmann::ordered_json(nullptr);
}

std::int8_t gesture_of(hal::HeadMotion m) noexcept {
  switch (m) {
    case hal::HeadMotion::Nod: return static_cast<std::int8_t>(hal::HeadGesture::Nodding);
    case hal::HeadMotion::Shake: return static_cast<std::int8_t>(hal::HeadGesture::Shaking);
    case hal::HeadMotion::None: break;
  }
  return static_cast<std::int8_t>(hal::HeadGesture::Still);
}

bool moving(std::int8_t g) noexcept {
  return g == static_cast<std::int8_t>(hal::HeadGesture::Nodding) ||
         g == static_cast<std::int8_t>(hal::HeadGesture::Shaking);
}

}  // namespace

void HeadMotionCounts::add(const HeadMotionCounts& o) noexcept {
  nod_episodes += o.nod_episodes;
  nod_detected += o.nod_detected;
  shake_episodes += o.shake_episodes;
  shake_detected += o.shake_detected;
  false_alarms += o.false_alarms;
  still_s += o.still_s;
}

double HeadMotionCounts::nod_recall() const noexcept {
  return ratio(static_cast<double>(nod_detected), static_cast<double>(nod_episodes));
}
double HeadMotionCounts::shake_recall() const noexcept {
  return ratio(static_cast<double>(shake_detected), static_cast<double>(shake_episodes));
}
double HeadMotionCounts::false_alarms_per_min() const noexcept {
  return ratio(static_cast<double>(false_alarms), still_s / 60.0);
}

void HeadMotionScorer::close(Episode& e) {
  if (e.motion != hal::HeadMotion::None) {
    const int window = std::min(e.frames, static_cast<int>(std::lround(kGestureWindowS * fps_)));
    if (2 * e.matched >= window && window > 0) {
      const bool nod = e.motion == hal::HeadMotion::Nod;
      (nod ? c_.nod_episodes : c_.shake_episodes) += 1;
      (nod ? c_.nod_detected : c_.shake_detected) += e.detected ? 1 : 0;
    }
  }
  e = {};
}

void HeadMotionScorer::update(const hal::People& people, const hal::FrameTruth& truth) {
  if (!started_) {
    last_.fill(hal::kNotAnalysed);
    started_ = true;
  }
  // Each truth person's published gesture: of the first published person
  // matched to them, kNotAnalysed when none is.
  std::array<std::int8_t, hal::kMaxTruthPeople> now;
  now.fill(hal::kNotAnalysed);
  std::array<bool, hal::kMaxTruthPeople> matched{};
  for (const hal::Person& p : people.view()) {
    const int t = person_at({p.head_px[0], p.head_px[1]}, truth);
    if (t < 0 || matched[static_cast<std::size_t>(t)]) continue;
    matched[static_cast<std::size_t>(t)] = true;
    now[static_cast<std::size_t>(t)] = p.head_motion;
  }
  const int window = static_cast<int>(std::lround(kGestureWindowS * fps_));
  for (std::size_t i = 0; i < episode_.size(); ++i) {
    const hal::HeadMotion m = static_cast<int>(i) < truth.count && truth.people[i].in_view ? truth.people[i].motion
                                                                                           : hal::HeadMotion::None;
    Episode& e = episode_[i];
    if (m != e.motion) close(e);
    e.motion = m;
    if (m != hal::HeadMotion::None) {
      if (e.frames < window) {
        e.matched += matched[i] ? 1 : 0;
        e.detected = e.detected || (matched[i] && now[i] == gesture_of(m));
      }
      ++e.frames;
    } else if (matched[i]) {
      c_.still_s += 1.0 / fps_;
      c_.false_alarms += moving(now[i]) && now[i] != last_[i] ? 1 : 0;
    }
    last_[i] = now[i];
  }
}

HeadMotionCounts HeadMotionScorer::counts() {
  for (Episode& e : episode_) close(e);
  return c_;
}

void head_motion_json(const HeadMotionCounts& c, nlohmann::ordered_json& j) {
  j["nod_episodes"] = c.nod_episodes;
  j["nod_episode_recall"] = num(c.nod_recall());
  j["shake_episodes"] = c.shake_episodes;
  j["shake_episode_recall"] = num(c.shake_recall());
  j["head_motion_still_min"] = num(c.still_s / 60.0);
  j["head_motion_false_alarms"] = c.false_alarms;
  j["head_motion_false_alarms_per_min"] = num(c.false_alarms_per_min());
}

void print_head_motion_header() { std::printf(" %9s %9s %8s\n", "nod (n)", "shake (n)", "FA/min"); }

void print_head_motion_columns(const HeadMotionCounts& c) {
  std::printf(" %5.3f (%lld) %5.3f (%lld) %4.2f/%.1f\n", c.nod_recall(), static_cast<long long>(c.nod_episodes),
              c.shake_recall(), static_cast<long long>(c.shake_episodes), c.false_alarms_per_min(), c.still_s / 60.0);
}

}  // namespace rapport::eval
