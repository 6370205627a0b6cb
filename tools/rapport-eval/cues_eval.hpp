// rapport-eval cues: the face cue as the daemon runs it (detection, tracking
// and the cue table over a rendered scenario) scored against the synthetic
// truth, person by person and frame by frame: the head-pose class against
// the truth's pinned bin (learning::pose_class), yaw and pitch against the
// truth's, the smile against the truth's flag. The truth's pose is taken
// relative to the line of sight to the camera (what the camera sees, and
// what GENKI's labels mean), not the room's axes the scenario gives it in.
//
// Scored: each published person matched to the in-view truth person whose
// head is nearest (within half the truth face's width), when that face is
// at least kMinFacePx wide, mostly in the image and unoccluded (FaceTruth).
// A matched person the cue could not crop counts as wrong.
//
// The scores: each published person matched to any in-view truth person
// (the nearest head) is compared with the oracle's interest and HR for that
// person (score_oracle.hpp), and AmountNonOccluded with the truth's visible
// fraction. GHR per [[activity]] of the scenario likewise (ghr_abs_error).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "arms_eval.hpp"
#include "head_motion_eval.hpp"
#include "rapport/daemon/config.hpp"
#include "rapport/hal/status.hpp"

namespace rapport::eval {

// The cascade's smallest face, and the bar for scoring a face.
inline constexpr int kMinFacePx = 24;
// The bar for "the oracle has a most responsive person".
inline constexpr double kTopGap = 0.1;

struct CuesOptions {
  daemon::Config config;  // [detection], [body], [tracking], [cues]
  int max_frames = 0;     // 0: the scenario's length
  std::optional<std::uint64_t> seed;
  // Print, on stderr, each frame whose top person by HR differs from the
  // oracle's: per person the published and the oracle's HR and inputs.
  bool explain = false;
};

struct CuesCounts {
  bool genki_faces = false;  // the scenario's people wear GENKI faces
  std::int64_t frames = 0, matched = 0, unseen = 0;
  std::array<std::array<std::int64_t, 3>, 3> confusion{};  // [truth bin][class]
  double yaw_abs_sum = 0, pitch_abs_sum = 0;
  std::int64_t smile_right = 0;
  // The scores against the oracle (score_oracle.hpp), over every published
  // person matched to an in-view truth person (person_at).
  std::int64_t scored = 0;
  double interest_abs_sum = 0, hr_abs_sum = 0, non_occluded_abs_sum = 0;
  // Frames with two or more matched people whose oracle HRs differ by more
  // than kTopGap at the top, and those where the published HR has the same
  // person on top.
  std::int64_t top_frames = 0, top_agree = 0;
  ArmsCounts arms;               // arms_eval.hpp
  HeadMotionCounts head_motion;  // head_motion_eval.hpp
  // GHR over the scenario's [[activity]]s: per activity and truth person,
  // the mean published HR (GHR/N) against the oracle's over the same
  // frames (those the person was published and matched in).
  std::int64_t ghr_pairs = 0;
  double ghr_abs_sum = 0;
  // The Cues stage's time per frame with people, ms (unbounded, one core).
  std::vector<double> cues_ms;

  void add(const CuesCounts& o);
  std::int64_t pose_right() const noexcept;
  std::int64_t seen() const noexcept { return matched - unseen; }
};

Result<CuesCounts> evaluate_cues(const std::string& scenario, const CuesOptions& options);

nlohmann::ordered_json to_json(const CuesCounts& c);
void print_cues_header();
void print_cues_row(const std::string& name, const CuesCounts& c);

}  // namespace rapport::eval
