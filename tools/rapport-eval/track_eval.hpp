// rapport-eval track: runs a tracker over synthetic scenarios behind the
// real detection stage and scores it against the ground truth (issue 5).
//
// Every tracker sees the same frames and the same detections: the scenario
// is rendered and the detection stage (stereo, background, faces) runs once
// per frame; then each seed's tracker instance runs on that frame with its
// own occlusion map, and the faces are verified (FST1/FST2, distNewFace)
// against that instance's tracks. A track starts on an accepted face, for
// every tracker alike (the same initialisation); the FLPF then lives by its
// life cycle, a baseline until its head leaves the image.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rapport/daemon/config.hpp"
#include "rapport/hal/status.hpp"
#include "track_metrics.hpp"

namespace rapport::eval {

// "flpf" and "pf" (the probabilistic tracker): ours, in the PeopleTracker's
// life cycle; "nummiaro", "camshift", "csrt", "kcf": the baselines of
// perception/baselines.
inline constexpr const char* kTrackers[] = {"flpf", "pf", "nummiaro", "camshift", "csrt", "kcf"};
bool is_stochastic(const std::string& tracker) noexcept;

struct TrackOptions {
  daemon::DetectionSettings detection;
  daemon::TrackingSettings tracking;
  std::string tracker = "flpf";
  int seeds = 30;                           // tracker seeds; deterministic trackers run one
  int max_frames = 0;                       // 0: the scenario's length
  std::optional<std::uint64_t> scene_seed;  // overrides the scenario's (sensor noise)
  int trace_seed = -1;                      // >= 0: per frame on stderr, the faces, the truth and this seed's tracks
};

struct TrackRun {
  std::vector<TrackMetrics> per_seed;
  std::vector<float> step_ms;   // one tracker's step on one frame, every seed
  std::vector<float> frame_ms;  // all of one instance's trackers on one frame
  std::int64_t frames = 0;

  void add(const TrackRun& o);  // per_seed merged seed by seed
};

Result<TrackRun> evaluate_track(const std::string& scenario, const TrackOptions& options);

nlohmann::ordered_json to_json(const TrackRun& run);
void print_track_header(const std::string& tracker);
void print_track_row(const std::string& name, const TrackRun& run);

}  // namespace rapport::eval
