// rapport-eval detect: runs the detection stage over synthetic scenarios and
// scores it against the ground truth (issue 4's metrics).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rapport/daemon/config.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/perception/frame/people_frame.hpp"
#include "truth.hpp"

namespace rapport::eval {

struct DetectOptions {
  daemon::DetectionSettings settings;
  int max_frames = 0;                 // 0: the scenario's length
  std::optional<std::uint64_t> seed;  // overrides the scenario's
  bool explain = false;               // print every true face the stage rejected, with the tests' inputs
};

// A phase of a robot that turns (the scenario's camera pan): frames on the
// near field (moving, or relearning after it), and frames on the relearnt
// background after a motion.
struct PhaseCounts {
  std::int64_t frames = 0, expected = 0, found = 0, raw_found = 0, accepted = 0, accepted_true = 0;
  void add(const PhaseCounts& o);
};

// Counts over frames; merging two is adding them (overall = sum).
struct DetectCounts {
  using Bands = std::array<std::int64_t, kBands.size()>;
  std::int64_t frames = 0;                 // scored (a background learnt, or the near field)
  std::int64_t learning_frames = 0;        // skipped while the background was learnt at start
  Bands expected{}, found{}, raw_found{};  // visible frontal faces, by truth distance
  Bands accepted{}, accepted_true{};       // accepted people, by measured depth
  Bands raw{}, raw_true{};                 // raw detector faces, by measured depth
  std::int64_t expected_07_3 = 0, found_07_3 = 0, raw_found_07_3 = 0;  // 0.7-3 m
  std::int64_t poster_raw = 0, poster_accepted = 0;                    // raw faces on face posters
  PhaseCounts near_field, after_motion;
  std::vector<float> stage_ms, stereo_ms, background_ms, background_faces_ms, faces_ms, tests_ms;  // per frame

  void add(const DetectCounts& o);
};

// The q-quantile (0..1) of a sample, nearest rank; NaN when empty.
float percentile(std::vector<float> v, double q);

// The frame's perception as the daemon builds it from the settings, with
// the scenario's camera height for the height gate; the production cue
// table with `cues`, else no cues. `shared`: see PeopleFrame::init.
Result<std::unique_ptr<perception::PeopleFrame>> make_people(
    const drivers::synthetic::Scenario& sc, const hal::StereoCalibration& calib,
    const daemon::DetectionSettings& detection, const daemon::TrackingSettings& tracking,
    perception::PeopleDetector* shared = nullptr, const daemon::CueSettings* cues = nullptr);

Result<DetectCounts> evaluate_detect(const std::string& scenario, const DetectOptions& options);

nlohmann::ordered_json to_json(const DetectCounts& c);
void print_table(const std::string& name, const DetectCounts& c);
void print_header();

}  // namespace rapport::eval
