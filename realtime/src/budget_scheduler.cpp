#include "rapport/realtime/budget_scheduler.hpp"

#include <cmath>
#include <limits>

namespace rapport::realtime {

namespace {
std::int64_t ms_to_ns(double ms) noexcept { return static_cast<std::int64_t>(std::llround(ms * 1e6)); }
}  // namespace

const char* stage_name(Stage s) noexcept {
  const auto i = static_cast<std::size_t>(s);
  return i < kStageCount ? kStageNames[i] : "?";
}

bool BudgetConfig::valid() const noexcept {
  if (!(fps > 0.0) || !std::isfinite(fps)) return false;
  double sum = 0.0;
  for (double b : stage_budget_ms) {
    if (!(b >= 0.0) || !std::isfinite(b)) return false;
    sum += b;
  }
  return sum <= 1000.0 / fps + 1e-9;
}

std::int64_t TrackerAllowance::remaining_ns() const noexcept {
  const std::int64_t left = deadline_ns_ - sched_->now();
  return left > 0 ? left : 0;
}

std::int64_t TrackerAllowance::units_affordable(std::int64_t ns_per_unit) const noexcept {
  const std::int64_t left = remaining_ns();
  if (ns_per_unit <= 0) return left > 0 ? std::numeric_limits<std::int64_t>::max() : 0;
  return left / ns_per_unit;
}

void TrackerAllowance::note_cut() noexcept {
  if (cut_) return;
  cut_ = true;
  ++sched_->tracker_cuts_;
  if (slot_ >= 0 && slot_ < kTrackerSlots) ++sched_->slot_cuts_[static_cast<std::size_t>(slot_)];
}

BudgetScheduler::BudgetScheduler(const BudgetConfig& cfg, Clock clock) noexcept
    : cfg_(cfg), clock_(clock != nullptr ? clock : &now_ns) {
  if (!cfg_.valid()) {
    config_valid_ = false;
    cfg_ = BudgetConfig{};
  }
  frame_budget_ns_ = ms_to_ns(1000.0 / cfg_.fps);
  for (std::size_t i = 0; i < kStageCount; ++i) stage_budget_ns_[i] = ms_to_ns(cfg_.stage_budget_ms[i]);
}

void BudgetScheduler::begin_frame() noexcept {
  frame_start_ = clock_();
  in_frame_ = true;
}

std::int64_t BudgetScheduler::end_frame() noexcept {
  if (!in_frame_) return 0;
  const std::int64_t d = clock_() - frame_start_;
  in_frame_ = false;
  frame_hist_.record(d);
  ++frames_;
  if (d > frame_budget_ns_) ++deadline_misses_;
  return d;
}

void BudgetScheduler::record_stage(Stage s, std::int64_t ns) noexcept {
  const std::size_t i = idx(s);
  if (i >= kStageCount) return;
  stage_hist_[i].record(ns);
  if (ns > stage_budget_ns_[i]) ++overruns_[i];
}

TrackerAllowance BudgetScheduler::tracker_slot(int slot) noexcept {
  const std::int64_t t = clock_();
  std::int64_t budget = 0;
  if (slot >= 0 && slot < kTrackerSlots) budget = stage_budget_ns_[idx(tracker_stage(slot))];
  std::int64_t deadline = t + budget;
  if (in_frame_ && frame_start_ + frame_budget_ns_ < deadline) deadline = frame_start_ + frame_budget_ns_;
  return TrackerAllowance(*this, slot, deadline);
}

std::uint64_t BudgetScheduler::tracker_budget_cuts(int slot) const noexcept {
  return slot >= 0 && slot < kTrackerSlots ? slot_cuts_[static_cast<std::size_t>(slot)] : 0;
}

StageSummary BudgetScheduler::stage_summary(Stage s) const noexcept {
  const LatencyHistogram& h = stage_hist_[idx(s)];
  return {h.p50_ns(), h.p99_ns(), h.max_ns(), h.count(), overruns_[idx(s)]};
}

StageSummary BudgetScheduler::frame_summary() const noexcept {
  return {frame_hist_.p50_ns(), frame_hist_.p99_ns(), frame_hist_.max_ns(), frame_hist_.count(), deadline_misses_};
}

void BudgetScheduler::reset_stats() noexcept {
  frame_hist_.reset();
  for (auto& h : stage_hist_) h.reset();
  overruns_.fill(0);
  slot_cuts_.fill(0);
  frames_ = 0;
  deadline_misses_ = 0;
  tracker_cuts_ = 0;
}

}  // namespace rapport::realtime
