// One frame of perception, in the thesis' order (Fig. 3.8), owned by one
// object that the daemon, rapport-eval and the tests call alike:
//
//   detect, first half   grey, disparity, distance image, foreground, faces
//   track                every tracked person nearest first, each with the
//                        particles its slot's time affords, drawn into the
//                        occlusion map so farther people see what is hidden
//   detect, second half  the new faces against the tracked people and the
//                        map (distNewFace, FST1, FST2); tracks start and end
//   cues                 every cue of the table, person by person, nearest
//                        first, while the Cues budget lasts
//   result               the people as published (hal::People), the faces
//
// Pure computation: nothing here allocates, locks or does I/O after init().
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include <opencv2/core/mat.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/person.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/hal/stereo_frame.hpp"
#include "rapport/perception/cues/cue.hpp"
#include "rapport/perception/detection/detection_frame.hpp"
#include "rapport/perception/detection/people_detector.hpp"
#include "rapport/perception/frame/frame_budget.hpp"
#include "rapport/perception/tracking/people_tracker.hpp"

namespace rapport::perception {

struct PeopleFrameConfig {
  bool detection = true;  // off: run() does nothing and reports nobody
  DetectionConfig detector;
  bool tracking = true;  // off: faces are tested, nobody is followed
  TrackingConfig tracker;
};

// The rule bases the frame needs (config/fuzzy): FST1, FST2 and the FLPF's.
struct PeopleRuleBases {
  fuzzy::Engine fst1, fst2;
  FlpfRuleBases flpf;
};
// Reads them from `dir` ("": the built-in ones). Start-up only.
Result<PeopleRuleBases> load_people_rule_bases(const std::string& dir);

// Since init().
struct FrameTotals {
  std::uint64_t frames = 0;                                 // frames detection ran on
  std::uint64_t faces = 0;                                  // candidates reported
  std::uint64_t errors = 0;                                 // frames whose images did not fit
  std::array<std::uint64_t, kFaceOutcomeCount> outcomes{};  // by FaceOutcome
  std::uint64_t unlearnt = 0;                               // people the background had learnt, found and unlearnt
  TrackingTotals tracking{};
  std::uint64_t particle_cuts = 0;  // tracker steps given fewer particles than configured
  std::uint64_t cue_runs = 0;       // (person, cue) pairs processed
  std::uint64_t cue_skips = 0;      // (person, cue) pairs the Cues budget had no time for
};

struct FrameResult {
  bool detected = false;     // depth, foreground and faces were computed
  DetectionFrame detection;  // faces (views into the detector), valid until the next run()
  hal::People people;        // reported, nearest first
};

class PeopleFrame {
 public:
  PeopleFrame();
  ~PeopleFrame();
  PeopleFrame(const PeopleFrame&) = delete;
  PeopleFrame& operator=(const PeopleFrame&) = delete;

  // Builds the detector (unless `shared` is given: a detector whose first
  // half another PeopleFrame, or the caller, runs: evaluations that compare
  // tracker seeds on one detector's frames), the tracker and the cues of
  // `cues` (the production table, or a test's). Allocates everything.
  // `rules` are needed when detection is on.
  Status init(const PeopleFrameConfig& config, const hal::StereoCalibration& calib,
              std::optional<PeopleRuleBases> rules, std::span<const cues::CueEntry> cues,
              const cues::CueSetup& cue_setup, PeopleDetector* shared = nullptr);

  // The whole frame, rectified (left and right CV_8UC3).
  const FrameResult& run(const hal::StereoFrame& frame, FrameBudget& budget) noexcept;
  // The frame after the detector's first half, which someone else ran on a
  // shared detector: `faces` are that frame's candidates.
  const FrameResult& run_after_detection(const hal::StereoFrame& frame, std::span<const cv::Rect> faces,
                                         FrameBudget& budget) noexcept;

  const FrameResult& last() const noexcept { return result_; }
  const FrameTotals& totals() const noexcept { return totals_; }
  bool enabled() const noexcept { return detector_ != nullptr; }
  const PeopleDetector& detector() const noexcept { return *detector_; }
  PeopleDetector& detector() noexcept { return *detector_; }
  const PeopleTracker* tracker() const noexcept { return tracking_ ? &tracker_ : nullptr; }
  const OcclusionMap& occlusion() const noexcept { return *occlusion_; }
  std::span<const std::unique_ptr<cues::Cue>> cue_instances() const noexcept { return {cues_.data(), cue_count_}; }

 private:
  void step_tracks(FrameBudget& budget) noexcept;
  void count(const DetectionFrame& d) noexcept;
  void publish_people() noexcept;
  void run_cues(const hal::StereoFrame& frame, FrameBudget& budget) noexcept;

  static constexpr std::size_t kMaxCues = 16;

  std::unique_ptr<PeopleDetector> owned_;
  PeopleDetector* detector_ = nullptr;
  PeopleTracker tracker_;
  bool tracking_ = false;
  OcclusionMap own_occlusion_;
  OcclusionMap* occlusion_ = &own_occlusion_;
  hal::StereoCalibration calib_;
  BodyModel body_;
  std::array<std::unique_ptr<cues::Cue>, kMaxCues> cues_;
  std::size_t cue_count_ = 0;
  std::array<std::int64_t, kMaxCues> cue_cost_ns_{};  // recent cost of one person, per cue
  std::array<int, hal::kMaxPeople> slot_ids_{};       // the track id each cue slot last saw
  std::array<int, hal::kMaxPeople> reported_slots_{};
  FrameResult result_{};
  FrameTotals totals_{};
  // Cost of one particle, learnt (exponential average of the slots' time per
  // particle evaluated): what a slot's remaining time is divided by.
  double ns_per_particle_ = 10'000.0;
};

}  // namespace rapport::perception
