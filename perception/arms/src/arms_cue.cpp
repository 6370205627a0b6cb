#include "rapport/perception/arms/arms_cue.hpp"

#include <algorithm>
#include <cmath>

namespace rapport::perception::arms {

namespace {

float ramp(float v, float lo, float hi) noexcept { return std::clamp((v - lo) / (hi - lo), 0.f, 1.f); }

}  // namespace

void CellWindow::push(const Cells& c) noexcept {
  cells_[static_cast<std::size_t>(next_)] = c;
  next_ = (next_ + 1) % capacity_;
  count_ = std::min(count_ + 1, capacity_);
}

float CellWindow::now() const noexcept {
  if (count_ == 0) return 0.f;
  const int last = (next_ + capacity_ - 1) % capacity_;
  return static_cast<float>(cells_[static_cast<std::size_t>(last)].count());
}

float CellWindow::swept() const noexcept {
  Cells any;
  for (int i = 0; i < count_; ++i) any |= cells_[static_cast<std::size_t>(i)];
  return static_cast<float>(any.count());
}

float CellWindow::mean() const noexcept {
  std::size_t n = 0;
  int frames = 0;
  for (int i = 0; i < count_; ++i) {
    const std::size_t k = cells_[static_cast<std::size_t>(i)].count();
    n += k;
    frames += k > 0 ? 1 : 0;
  }
  return frames > 0 ? static_cast<float>(n) / static_cast<float>(frames) : 0.f;
}

ArmEstimate estimate_arm(const CellWindow& raised, const CellWindow& extended, float extended_area_m2,
                         const ArmDegrees& d) noexcept {
  ArmEstimate e;
  // A region's arm moves when it sweeps more cells than it covers; a window
  // that has not filled yet cannot tell.
  const auto region = [&](const CellWindow& w, float there_now, float there_at_all, float& still, float& moving) {
    const float mean = w.mean();
    const float sweep = mean > 0.f && w.frames() >= 3 ? w.swept() / std::max(mean, 1.f) : 1.f;
    const float m = ramp(sweep, d.sweep_lo, d.sweep_hi);
    moving = std::min(there_at_all, m);
    still = std::min(there_now, 1.f - m);
  };
  region(raised, ramp(raised.now(), d.raised_lo, d.raised_hi), ramp(raised.swept(), d.raised_lo, d.raised_hi), e.raised,
         e.moving_raised);
  const float ext = ramp(extended_area_m2, d.extended_lo_m2, d.extended_hi_m2);
  region(extended, ext, std::max(ext, ramp(extended.swept(), 2.f, 4.f)), e.extended, e.moving_extended);
  return e;
}

hal::ArmReport arm_report(const ArmEstimate& e) noexcept {
  hal::ArmReport r;
  r.raised = e.raised;
  r.extended = e.extended;
  r.moving = std::max(e.moving_raised, e.moving_extended);
  const float best = std::max({r.raised, r.extended, r.moving});
  if (best < 0.5f) r.state = hal::ArmPose::Down;
  else if (best == r.moving) r.state = hal::ArmPose::Moving;
  else if (best == r.raised) r.state = hal::ArmPose::Raised;
  else r.state = hal::ArmPose::Extended;
  return r;
}

Status ArmsCue::init(const cues::CueSetup& setup) {
  setup_ = setup;
  if (Status s = regions_.init(ArmsConfig{}, setup.calib); !s) return s;
  if (Status s = systems_.init(setup.fuzzy_dir); !s) return s;
  for (State& st : state_) {
    for (int k = 0; k < 2; ++k) {
      st.raised[static_cast<std::size_t>(k)].set_capacity(kMotionWindowFrames);
      st.extended[static_cast<std::size_t>(k)].set_capacity(kMotionWindowFrames);
    }
  }
  for (int s = 0; s < hal::kMaxPeople; ++s) start(s);
  return Status::ok();
}

void ArmsCue::start(int slot) noexcept {
  State& s = state_[static_cast<std::size_t>(slot)];
  for (int k = 0; k < 2; ++k) {
    s.raised[static_cast<std::size_t>(k)].reset();
    s.extended[static_cast<std::size_t>(k)].reset();
  }
  s.arms = {};
  s.ai.reset();
  s.gated = false;
}

void ArmsCue::process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept {
  State& s = state_[static_cast<std::size_t>(person.slot)];
  ArmsMeasurement m;
  if (frame.depth && frame.occlusion && frame.foreground && person.track)
    m = regions_.measure(*frame.depth, frame.occlusion->labels(), *frame.foreground, person.track->head_px,
                         person.track->depth_m, person.track->label);
  // A frame without a silhouette counts as no arm seen: it neither raises
  // nor sweeps.
  scores::ArmCounts counts;
  for (int k = 0; k < 2; ++k) {
    const auto i = static_cast<std::size_t>(k);
    s.raised[i].push(m.side[i].raised);
    s.extended[i].push(m.side[i].extended);
    const ArmEstimate e = estimate_arm(s.raised[i], s.extended[i], m.side[i].extended_area_m2, degrees_);
    s.arms[i] = arm_report(e);
    counts.raised += static_cast<double>(e.raised);
    counts.extended += static_cast<double>(e.extended);
    counts.moving_raised += static_cast<double>(e.moving_raised);
    counts.moving_extended += static_cast<double>(e.moving_extended);
  }
  s.ai.update(systems_.arms_fuzzy(counts), setup_.smoothing.arms_delta);
  s.gated = cues::gestures_gated(setup_, *person.out);
}

void ArmsCue::report(int slot, hal::Person& out) const noexcept {
  const State& s = state_[static_cast<std::size_t>(slot)];
  out.arms[0] = s.arms[0];
  out.arms[1] = s.arms[1];
  const double ai = s.ai.value();
  const float published = std::isfinite(ai) ? static_cast<float>(ai) : 0.f;
  out.arms_information = published;
  out.attention_demand = s.gated ? 0.f : published;
  out.gestures_gated = s.gated;
}

}  // namespace rapport::perception::arms
