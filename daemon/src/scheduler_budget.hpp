// The pipeline's FrameBudget: perception's parts timed as the scheduler's
// stages, each tracker given its slot's allowance, the cues the rest of
// their stage budget. Pipeline thread only.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>

#include "rapport/perception/frame/frame_budget.hpp"
#include "rapport/realtime/budget_scheduler.hpp"

namespace rapport::daemon {

class SchedulerBudget final : public perception::FrameBudget {
 public:
  explicit SchedulerBudget(realtime::BudgetScheduler& sched) noexcept : sched_(sched) {}

  void begin(Part part, int index) noexcept override {
    part_ = part;
    if (part == Part::Track) allowance_.emplace(sched_.tracker_slot(index));
    else allowance_.reset();
    start_ns_ = sched_.now();
  }
  std::int64_t end(Part part, int index) noexcept override {
    const std::int64_t ns = sched_.now() - start_ns_;
    switch (part) {
      case Part::Detect: detect_ns_ += ns; break;  // two halves: one stage, see record_detect()
      case Part::Track: sched_.record_stage(realtime::tracker_stage(index), ns); break;
      case Part::Cues: sched_.record_stage(realtime::Stage::Cues, ns); break;
    }
    return ns;
  }
  std::int64_t remaining_ns() const noexcept override {
    if (allowance_) return allowance_->remaining_ns();
    const realtime::Stage stage = part_ == Part::Cues ? realtime::Stage::Cues : realtime::Stage::Detect;
    const std::int64_t stage_left = sched_.stage_budget_ns(stage) - (sched_.now() - start_ns_);
    return std::max<std::int64_t>(0, std::min(stage_left, sched_.frame_remaining_ns()));
  }
  void note_cut() noexcept override {
    if (allowance_) allowance_->note_cut();
  }
  std::int64_t now_ns() const noexcept override { return sched_.now(); }

  // After the frame: records the Detect stage (both halves) and forgets the
  // last tracker's allowance.
  void finish_frame(bool detected) noexcept {
    if (detected) sched_.record_stage(realtime::Stage::Detect, detect_ns_);
    detect_ns_ = 0;
    allowance_.reset();
  }

 private:
  realtime::BudgetScheduler& sched_;
  std::optional<realtime::TrackerAllowance> allowance_;  // while a Track part runs, and until the next part
  Part part_ = Part::Detect;
  std::int64_t start_ns_ = 0;
  std::int64_t detect_ns_ = 0;
};

}  // namespace rapport::daemon
