// The thesis' scores as functions of their cues: the formulas around the
// rule bases of config/fuzzy (README "Formulas the C++ side implements").
// The score cues (score_cues.hpp) feed them the measured cues; rapport-eval's
// oracle feeds them the synthetic truth, through the same code.
//
//   Attention  HP(t) = alpha HP(t-1) + (1 - alpha) SVMOut(t)       Eq. 4.1-4.2
//   Interest   Interest.fcl (Attention, Distance, Angle)            Sec. 4.1.2
//   AI         RAfuzzy = max(RAP, RAM), smoothed by delta           Eq. 5.4
//   HR         mu_close(D) FLFS2 + mu_far(D) FLFS1, 0 beyond d_max  Eq. 5.7
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "rapport/hal/status.hpp"
#include "rapport/perception/fuzzy/engine.hpp"
#include "rapport/perception/fuzzy/explain.hpp"

namespace rapport::perception::scores {

// The rule bases ScoreSystems loads (config/fuzzy/NAME.fcl), for
// --check-config's list.
inline constexpr std::array<std::string_view, 6> kScoreRuleBases = {"Interest", "FLFS1", "FLFS2", "SLFS", "RAP", "RAM"};

// Eq. 4.1: the head-pose class as a number: A (frontal) 1, B 0.5, C 0. A
// face the cue could not see (-1) counts as C: nobody looking at the robot.
double svm_out(int head_pose) noexcept;

// The thesis' exponential smoothing (Eq. 4.2, 4.5, 5.4): the first value as
// it is, then x = a x + (1 - a) v.
class Smoothed {
 public:
  void reset() noexcept { started_ = false; }
  double update(double v, double a) noexcept {
    value_ = started_ ? a * value_ + (1.0 - a) * v : v;
    started_ = true;
    return value_;
  }
  double value() const noexcept { return started_ ? value_ : 0.0; }

 private:
  double value_ = 0.0;
  bool started_ = false;
};

// Chapter 5's inputs for one person and frame.
struct ResponseInputs {
  double frontal = 0;       // AverageFrontalFace(P), Eq. 5.2
  double smile = 0;         // AverageSmile(P), Eq. 5.6
  double arms = 0;          // AI(P), Eq. 5.4
  double non_occluded = 1;  // AmountNonOccluded(P), Eq. 5.3
  double distance_m = 0;    // D(P)
};

// Every stage, for explanations and the oracle's comparison.
struct Response {
  double hrfs1 = 0, hrfs2 = 0;              // OutFLFS1, OutFLFS2
  double weight_close = 0, weight_far = 0;  // SLFS: mu_Close(D), mu_Far(D)
  double hr = 0;
};

// Arms as counted for RAP and RAM (Sec. 4.2.1): arms in [0, 2].
struct ArmCounts {
  double raised = 0, extended = 0, moving_raised = 0, moving_extended = 0;
};

// The rule bases of the scores, with their workspaces: one instance per
// thread. init() loads and allocates; the rest neither allocates nor locks.
class ScoreSystems {
 public:
  // `fuzzy_dir` as load_rule_base ("" for the built-in copies).
  Status init(const std::string& fuzzy_dir);

  // Sec. 4.1.2: Attention = HP, distance in metres, bearing in degrees.
  double interest(double attention, double distance_m, double angle_deg) noexcept;
  // Chapter 5; HR is 0 beyond d_max (the distance input's range end) and
  // for an unknown distance.
  Response human_response(const ResponseInputs& in) noexcept;
  // max(RAP, RAM), before Eq. 5.4's smoothing.
  double arms_fuzzy(const ArmCounts& arms) noexcept;
  double d_max_m() const noexcept { return d_max_m_; }

  // Why rule base `system` (an index of kScoreRuleBases) answers what it
  // does for `args`, in the order of the functions above (interest's
  // attention, distance, angle; FLFS1's frontal, arms, occlusion; ...).
  // Allocates: for ?EXPLAIN, never the per-frame path.
  Result<fuzzy::Explanation> explain(std::size_t system, std::array<double, 3> args) const;
  // The engine of that rule base, or null before init().
  const fuzzy::Engine* engine(std::size_t system) const noexcept {
    return system < kSystems && systems_[system].engine ? &*systems_[system].engine : nullptr;
  }

 private:
  // One rule base: its inputs and outputs found by name at init(), so a
  // user's file may order its variables as it likes.
  struct System {
    std::optional<fuzzy::Engine> engine;
    fuzzy::Workspace ws;
    std::array<int, 3> input{};  // our argument k -> the engine's input index
    std::array<int, 2> output{};
    std::array<double, 3> in{};
    std::array<double, 2> out{};
  };
  enum Index : std::size_t { kInterest, kFlfs1, kFlfs2, kSlfs, kRap, kRam, kSystems };
  // Outputs of `s` for the arguments `args` (in our order); NaN outputs if
  // the engine refused them.
  const std::array<double, 2>& run(System& s, std::array<double, 3> args) noexcept;
  static_assert(kSystems == kScoreRuleBases.size());
  std::array<System, kSystems> systems_{};
  double d_max_m_ = 5.0;
};

}  // namespace rapport::perception::scores
