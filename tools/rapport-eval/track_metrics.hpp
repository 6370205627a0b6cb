// rapport-eval track: scoring a tracker's output against the synthetic truth
// (issue 5). Pure computation: the harness renders frames, runs the tracker
// and feeds each frame's truth heads and tracks to a TrackScorer.
//
// Association rules (they define the metrics):
//  * Per frame, tracks are matched one-to-one to the *visible* truth heads,
//    greedily, nearest pair first (ties: earlier track, then earlier truth, in
//    the order given). A pair is admissible when the head-centre distance is
//    <= gate = max(kGateFaceWidths x truth face width, kGateMinPx).
//  * lost_frames: visible truth heads with no matched track in that frame.
//  * false_tracks: track-frames matched to no truth head. Of them,
//    coasting_frames are tracks whose bound person is in the truth list but
//    not visible (a tracker predicting through an occlusion), so a harness
//    can tell those from tracks on nothing.
//  * id_switches (CLEAR-MOT style, per truth person): a person matched to a
//    track id other than the last one they were matched to, *while that
//    previous track is still alive* (reported in this frame): the tracker
//    really confused two identities. An exchange of two people's tracks is
//    therefore 2 switches (one per person); a track hopping from A onto B is
//    1 (B's), and A is lost. A person matched to a new track after their old
//    track has died (left view, long occlusion) is no switch but `reacquired`.
//  * Error: every track is bound to the truth person it first matched and
//    keeps that binding for its life. rmse_px and size_rmse_px are over every
//    frame where the track exists and its bound person is visible, against
//    THAT person, matched or not: a track that drifts onto someone else or
//    onto the background keeps paying for it in the RMSE (as the thesis'
//    Table 3.4 measures each tracker against its person) instead of the
//    gate hiding it as a lost frame. Size error is the face width difference.
//    Tracks that never matched anyone have no error, only false_tracks.
//  * Track lifetime: a track id absent from a frame has died; its binding is
//    dropped, and the same id reappearing later is a new track. So ids may be
//    reused, but a harness that skips frames must not feed the gap as frames.
//
// Suggested rule for TruthHead::visible (the harness decides): the person's
// head centre is in the image (PersonTruth::in_view) and
// PersonTruth::visible_fraction >= 0.3, i.e. enough of head+torso shows to
// be trackable. face_width_px: the full projected face width (not clipped
// at the image border), e.g. fx * 0.17 m / (head depth - 0.11 m).
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace rapport::eval {

inline constexpr float kGateFaceWidths = 1.0f;
inline constexpr float kGateMinPx = 8.0f;

struct TruthHead {
  int person = -1;        // stable truth identity over the sequence
  cv::Point2f head_px{};  // head centre, reference image
  float face_width_px = 0.f;
  bool visible = false;  // trackable this frame (see the suggested rule above)
};

struct TrackedHead {
  int id = -1;  // the tracker's identity
  cv::Point2f head_px{};
  float face_width_px = 0.f;
};

// Counts and sums over frames. Merging two (add) is adding every count and
// sum (max for max_error_px); the RMSEs are recomputed from the summed
// squares, not averaged, so merging the metrics of two sequences equals
// scoring their concatenation when the two share no person or track ids
// (with shared ids one scorer would carry identities across the join).
struct TrackMetrics {
  std::int64_t frames = 0;
  std::int64_t truth_visible = 0;  // visible truth head-frames
  std::int64_t matched = 0;        // of them, matched to a track
  std::int64_t lost_frames = 0;    // truth_visible - matched
  std::int64_t id_switches = 0;
  std::int64_t reacquired = 0;       // person's new track after the old one died
  std::int64_t track_frames = 0;     // tracks reported, summed over frames
  std::int64_t false_tracks = 0;     // track-frames matched to nobody
  std::int64_t coasting_frames = 0;  // of them, bound person listed but not visible
  std::int64_t tracks = 0;           // track lifetimes seen
  std::int64_t error_frames = 0;     // track-frames with an error sample (bound person visible)
  std::int64_t drift_frames = 0;     // of them, beyond the gate from the bound person
  double sum_sq_px = 0.0;            // squared head-centre errors, px^2
  double sum_sq_size_px = 0.0;       // squared face-width errors, px^2
  double max_error_px = 0.0;
  double rmse_px = std::numeric_limits<double>::quiet_NaN();  // NaN: no error samples
  double size_rmse_px = std::numeric_limits<double>::quiet_NaN();

  void add(const TrackMetrics& o);
  void update_rmse();  // rmse_px, size_rmse_px from the sums
};

class TrackScorer {
 public:
  // Throws std::invalid_argument on a repeated person or track id in a frame,
  // or a non-finite position or width of a track or a visible person
  // (harness bugs: the rules need unique identities, the sums finite values).
  void add_frame(std::span<const TruthHead> truth, std::span<const TrackedHead> tracks);
  TrackMetrics result() const;

 private:
  struct Pair {
    float d;
    std::size_t track, truth;
  };
  TrackMetrics m_;
  std::unordered_map<int, int> bound_;       // live track id -> bound person (-1: none yet)
  std::unordered_map<int, int> last_track_;  // person -> last matched track id
  std::vector<Pair> pairs_;                  // reused per frame
  std::vector<int> track_match_, truth_match_;
};

// JSON has no NaN: an undefined value (no cases) is null.
nlohmann::ordered_json to_json(const TrackMetrics& m);

// Over seeds: the spread of each per-seed metric (Table 3.4 reports the mean
// over 30 seeds). sd is the sample standard deviation (0 for one seed);
// seeds whose value is undefined (NaN RMSE: no error samples) are left out
// of that metric, `n` says how many counted.
struct Spread {
  std::int64_t n = 0;
  double mean = 0.0, sd = 0.0, min = 0.0, max = 0.0;  // NaN when n == 0
};

struct SeedSummary {
  std::int64_t seeds = 0;
  // rmse_px, size_rmse_px, id_switches, lost_frames, lost_fraction,
  // reacquired, false_tracks, recall, in this order.
  std::vector<std::pair<std::string, Spread>> metrics;
  TrackMetrics pooled;  // all seeds merged
};

SeedSummary summarize_seeds(std::span<const TrackMetrics> per_seed);
nlohmann::ordered_json to_json(const SeedSummary& s);
nlohmann::ordered_json seeds_json(std::span<const TrackMetrics> per_seed);

}  // namespace rapport::eval
