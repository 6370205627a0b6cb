// The arms cue (thesis Sec. 4.2.1, 5.1.1): per person and frame, each arm's
// state (down, raised, extended, moving) with its degrees, and from them the
// counts of static and moving arms that RAP and RAM take: RAfuzzy =
// max(RAP, RAM), smoothed by [cues] arms_delta, is the attention demand
// (chapter 4, 0 while gestures are gated) and AI (Eq. 5.4, chapter 5).
//
// Moving (Sec. 4.2.1): "the number of pixels in the last frames should be
// higher (two or three times more) than for one arm that is only raised or
// extended". Here: the cells a region's arm covered over the last
// kMotionWindowFrames, against the cells it covers in a frame on average. A
// still arm covers the same cells (ratio near 1); a waving one sweeps (2-3).
#pragma once

#include <array>

#include "rapport/perception/arms/arm_regions.hpp"
#include "rapport/perception/cues/cue.hpp"
#include "rapport/perception/scores/score_systems.hpp"

namespace rapport::perception::arms {

// How an arm's cells become degrees: ramps between the two values.
struct ArmDegrees {
  // Occupied cells for "an arm is there": none below lo, sure from hi.
  float raised_lo = 2.f, raised_hi = 5.f;
  float extended_lo_m2 = 0.003f, extended_hi_m2 = 0.008f;  // area, m^2
  // Cells swept over the window / cells covered per frame, for "moving".
  float sweep_lo = 1.5f, sweep_hi = 2.2f;
};

// In frames, as the thesis counts its windows: 0.53 s at its 15 fps, most
// of a wave's swing (a hand waves at 1-2 Hz).
inline constexpr int kMotionWindowFrames = 8;
inline constexpr int kMaxWindowFrames = 16;

// One arm's degrees this frame (one side of ArmRegions' measurement).
struct ArmEstimate {
  float raised = 0, extended = 0;                // static
  float moving_raised = 0, moving_extended = 0;  // moving in that region
};

// The window of one region of one arm: the last frames' cells.
class CellWindow {
 public:
  void reset() noexcept { count_ = next_ = 0; }
  void push(const Cells& c) noexcept;
  // Cells covered now, covered in any frame of the window, and per frame
  // on average over the frames that covered any (an arm coming into the
  // region is not a sweep); 0 for an empty window.
  float now() const noexcept;
  float swept() const noexcept;
  float mean() const noexcept;
  int frames() const noexcept { return count_; }
  void set_capacity(int n) noexcept { capacity_ = n; }

 private:
  std::array<Cells, kMaxWindowFrames> cells_{};
  int capacity_ = 8, count_ = 0, next_ = 0;
};

// Degrees of one arm from its two windows.
// `extended_area_m2` is this frame's (SideCells).
ArmEstimate estimate_arm(const CellWindow& raised, const CellWindow& extended, float extended_area_m2,
                         const ArmDegrees& d) noexcept;
// The reported state: the largest of the degrees if it reaches 0.5, else down.
hal::ArmReport arm_report(const ArmEstimate& e) noexcept;

class ArmsCue final : public cues::Cue {
 public:
  Status init(const cues::CueSetup& setup) override;
  void start(int slot) noexcept override;
  void process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept override;
  void report(int slot, hal::Person& out) const noexcept override;

 private:
  struct State {
    std::array<CellWindow, 2> raised, extended;  // per side
    std::array<hal::ArmReport, 2> arms{};
    scores::Smoothed ai;
    bool gated = false;
  };
  cues::CueSetup setup_;
  ArmRegions regions_;
  ArmDegrees degrees_;
  scores::ScoreSystems systems_;
  std::array<State, hal::kMaxPeople> state_{};
};

}  // namespace rapport::perception::arms
