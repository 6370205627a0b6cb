// Frame-budget accounting for the pipeline thread.
//
// A frame has a fixed budget of 1/fps, split into stage budgets. The
// pipeline brackets each frame with begin_frame()/end_frame() and each stage
// with a RAII timer; the scheduler keeps a latency histogram per stage and
// for the whole frame, counts stage overruns and frame deadline misses, and
// hands each tracker an allowance it can spend (e.g. on particles).
//
// Threading: a BudgetScheduler is owned by one thread (the pipeline), which
// both records and reads the statistics and copies them into the status
// snapshot (published through a TripleBuffer). No member is shared with
// another thread, so nothing here is atomic, on purpose.
//
// Nothing allocates or makes a syscall after construction: the clock is
// clock_gettime(CLOCK_MONOTONIC), served from the vDSO.
#pragma once

#include <array>
#include <cstdint>

#include "rapport/hal/clock.hpp"
#include "rapport/hal/person.hpp"
#include "rapport/realtime/latency_histogram.hpp"

namespace rapport::realtime {

inline std::int64_t now_ns() noexcept { return hal::mono_ns(); }

// The pipeline's stages, in the order a frame runs them: one tracker stage
// per person tracked.
enum class Stage : std::uint8_t { Acquire, Detect, Track0, Track1, Track2, Track3, Cues, Publish, Count };
inline constexpr std::size_t kStageCount = static_cast<std::size_t>(Stage::Count);
inline constexpr int kTrackerSlots = hal::kMaxPeople;
static_assert(static_cast<int>(Stage::Cues) - static_cast<int>(Stage::Track0) == kTrackerSlots);

// The stages' names, as STATUS shows them; indexed by Stage.
inline constexpr std::array<const char*, kStageCount> kStageNames = {"acquire", "detect", "track0", "track1",
                                                                     "track2",  "track3", "cues",   "publish"};

const char* stage_name(Stage s) noexcept;
constexpr Stage tracker_stage(int slot) noexcept { return static_cast<Stage>(static_cast<int>(Stage::Track0) + slot); }

// The frame rate and the stage budgets: the one definition of their
// defaults ([pipeline] in rapportd.toml reads into it).
struct BudgetConfig {
  double fps = 15.0;
  // Per stage, in stage order. At 15 fps (a 66.7 ms frame) 60 ms are
  // allotted, the rest is slack for the stages' jitter.
  std::array<double, kStageCount> stage_budget_ms = {
      15.0,                 // acquire: pick up the frame, rectify
      15.0,                 // detect: stereo, background, faces, FST1/FST2
      5.0,  5.0, 5.0, 5.0,  // track0..3: one tracker each (the thesis' FLPF took 22.6 ms)
      8.0,                  // cues: pose, arms, nod/shake, smile, scores
      2.0,                  // publish: link, snapshot, report
  };
  // False if fps <= 0, a budget is negative, or the stages exceed the frame.
  bool valid() const noexcept;
};

// Summary of one histogram plus its overrun count (ns).
struct StageSummary {
  std::int64_t p50_ns = 0;
  std::int64_t p99_ns = 0;
  std::int64_t max_ns = 0;
  std::uint64_t count = 0;
  std::uint64_t overruns = 0;
};

class BudgetScheduler;

// Measures one stage from construction to destruction (or stop()).
class [[nodiscard]] StageTimer {
 public:
  StageTimer(BudgetScheduler& s, Stage stage) noexcept;
  ~StageTimer() { stop(); }
  StageTimer(StageTimer&& o) noexcept : sched_(o.sched_), stage_(o.stage_), start_(o.start_) { o.sched_ = nullptr; }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;
  StageTimer& operator=(StageTimer&&) = delete;
  // Records the stage now; later calls (and the destructor) do nothing.
  // Returns the stage's duration (0 if already stopped).
  std::int64_t stop() noexcept;

 private:
  BudgetScheduler* sched_;
  Stage stage_;
  std::int64_t start_;
};

// What a tracker may still spend this frame: until the earlier of its own
// stage budget (from when the allowance was taken) and the frame deadline.
class TrackerAllowance {
 public:
  TrackerAllowance(BudgetScheduler& s, int slot, std::int64_t deadline_ns) noexcept
      : sched_(&s), slot_(slot), deadline_ns_(deadline_ns) {}
  int slot() const noexcept { return slot_; }
  std::int64_t deadline_ns() const noexcept { return deadline_ns_; }
  std::int64_t remaining_ns() const noexcept;
  bool exhausted() const noexcept { return remaining_ns() <= 0; }
  // How many more units costing ns_per_unit each fit in what remains.
  std::int64_t units_affordable(std::int64_t ns_per_unit) const noexcept;
  // The tracker did less work than it wanted because the allowance ran out.
  // Counted at most once per allowance.
  void note_cut() noexcept;
  bool cut() const noexcept { return cut_; }

 private:
  BudgetScheduler* sched_;
  int slot_;
  std::int64_t deadline_ns_;
  bool cut_ = false;
};

class BudgetScheduler {
 public:
  using Clock = std::int64_t (*)() noexcept;

  // An invalid config falls back to the defaults (see config_was_valid()).
  explicit BudgetScheduler(const BudgetConfig& cfg = {}, Clock clock = &now_ns) noexcept;

  void begin_frame() noexcept;
  // Records the frame; counts a deadline miss if it exceeded the frame
  // budget. Returns the frame's duration (0 without a begin_frame()).
  std::int64_t end_frame() noexcept;
  StageTimer stage(Stage s) noexcept { return StageTimer(*this, s); }
  // For a stage timed elsewhere; counts an overrun above its budget.
  void record_stage(Stage s, std::int64_t ns) noexcept;
  TrackerAllowance tracker_slot(int slot) noexcept;

  std::int64_t now() const noexcept { return clock_(); }
  bool in_frame() const noexcept { return in_frame_; }
  std::int64_t frame_start_ns() const noexcept { return frame_start_; }
  std::int64_t frame_elapsed_ns() const noexcept { return in_frame_ ? clock_() - frame_start_ : 0; }
  std::int64_t frame_remaining_ns() const noexcept { return frame_budget_ns_ - frame_elapsed_ns(); }

  const BudgetConfig& config() const noexcept { return cfg_; }
  bool config_was_valid() const noexcept { return config_valid_; }
  std::int64_t frame_budget_ns() const noexcept { return frame_budget_ns_; }
  std::int64_t stage_budget_ns(Stage s) const noexcept { return stage_budget_ns_[idx(s)]; }

  const LatencyHistogram& frame_histogram() const noexcept { return frame_hist_; }
  const LatencyHistogram& stage_histogram(Stage s) const noexcept { return stage_hist_[idx(s)]; }
  std::uint64_t stage_overruns(Stage s) const noexcept { return overruns_[idx(s)]; }
  std::uint64_t frames() const noexcept { return frames_; }
  std::uint64_t deadline_misses() const noexcept { return deadline_misses_; }
  std::uint64_t tracker_budget_cuts() const noexcept { return tracker_cuts_; }
  std::uint64_t tracker_budget_cuts(int slot) const noexcept;
  StageSummary stage_summary(Stage s) const noexcept;
  StageSummary frame_summary() const noexcept;  // overruns = deadline misses

  // Clears the statistics (e.g. after warm-up); the config stays.
  void reset_stats() noexcept;

 private:
  friend class TrackerAllowance;
  static constexpr std::size_t idx(Stage s) noexcept { return static_cast<std::size_t>(s); }

  BudgetConfig cfg_;
  Clock clock_;
  bool config_valid_ = true;
  std::int64_t frame_budget_ns_ = 0;
  std::array<std::int64_t, kStageCount> stage_budget_ns_{};

  bool in_frame_ = false;
  std::int64_t frame_start_ = 0;

  LatencyHistogram frame_hist_;
  std::array<LatencyHistogram, kStageCount> stage_hist_{};
  std::array<std::uint64_t, kStageCount> overruns_{};
  std::array<std::uint64_t, kTrackerSlots> slot_cuts_{};
  std::uint64_t frames_ = 0;
  std::uint64_t deadline_misses_ = 0;
  std::uint64_t tracker_cuts_ = 0;
};

inline StageTimer::StageTimer(BudgetScheduler& s, Stage stage) noexcept : sched_(&s), stage_(stage), start_(s.now()) {}

inline std::int64_t StageTimer::stop() noexcept {
  if (sched_ == nullptr) return 0;
  const std::int64_t d = sched_->now() - start_;
  sched_->record_stage(stage_, d);
  sched_ = nullptr;
  return d;
}

}  // namespace rapport::realtime
