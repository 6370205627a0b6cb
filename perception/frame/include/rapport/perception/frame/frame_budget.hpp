// What one frame may spend, and where its time goes. PeopleFrame asks as it
// goes; the daemon answers from its BudgetScheduler (stage budgets, the
// frame deadline), evaluations and tests from an unbounded budget that
// records the parts' times.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

namespace rapport::perception {

class FrameBudget {
 public:
  // The timed parts of a frame (thesis Fig. 3.8). Detect is run in two
  // halves around the trackers; Track has an index, the tracker slot in the
  // order stepped (nearest first).
  enum class Part : std::uint8_t { Detect, Track, Cues };

  virtual ~FrameBudget() = default;
  virtual void begin(Part part, int index) noexcept = 0;
  // Returns the part's duration.
  virtual std::int64_t end(Part part, int index) noexcept = 0;
  // Time the running part may still spend; max() when unbounded.
  virtual std::int64_t remaining_ns() const noexcept = 0;
  // The running part did less than it wanted for lack of time (a tracker
  // given fewer particles, a cue skipped).
  virtual void note_cut() noexcept = 0;
  virtual std::int64_t now_ns() const noexcept = 0;
};

// No limit: every tracker gets its particles, every cue runs. Times each
// part (the last duration of each is kept for the caller to read).
class UnboundedBudget : public FrameBudget {
 public:
  void begin(Part part, int index) noexcept override;
  std::int64_t end(Part part, int index) noexcept override;
  std::int64_t remaining_ns() const noexcept override { return std::numeric_limits<std::int64_t>::max(); }
  void note_cut() noexcept override {}
  std::int64_t now_ns() const noexcept override;
  // The last duration of `part` (of the last tracker slot for Track).
  std::int64_t last_ns(Part part) const noexcept { return last_ns_[static_cast<std::size_t>(part)]; }

 private:
  std::int64_t start_ns_ = 0;
  std::array<std::int64_t, 3> last_ns_{};  // per Part
};

}  // namespace rapport::perception
