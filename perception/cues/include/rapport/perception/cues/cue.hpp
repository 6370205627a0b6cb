// The cue interface (after libcamera's IPA algorithms): every per-person cue
// of the thesis (head pose, smile, arms, nod/shake, chapters 4-5) and every
// score built on them (interest, HR) has the same hooks, and one static
// table (cue_table.hpp) lists them in the order they run. A new cue is one
// folder under perception/ plus one line in that table.
//
// Life cycle, all on the pipeline thread:
//   init()          start-up: reads the cue's files, allocates everything;
//   start(slot)     a new track took tracker slot `slot`: forget its history;
//   process()       per frame and person, nearest first, when the Cues stage
//                   has time for it (see CueRunner); reads the frame and the
//                   person, keeps its results in the slot's state;
//   report()        every frame and person, after process() or in its place
//                   when it was skipped: writes the cue's published fields.
// process() and report() must not allocate, lock or do I/O, and take
// bounded time.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include <opencv2/core/mat.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/person.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/perception/detection/detection_frame.hpp"
#include "rapport/perception/people/occlusion_map.hpp"
#include "rapport/perception/people/projection.hpp"
#include "rapport/perception/tracking/track.hpp"

namespace rapport::perception::cues {

// The thesis' smoothing factors ([cues] attention_alpha, arms_delta,
// head_motion_alpha): it determined them experimentally and does not print
// them.
struct Smoothing {
  double attention_alpha = 0.8;    // HP, Eq. 4.2
  double arms_delta = 0.8;         // AI, Eq. 5.4
  double head_motion_alpha = 0.8;  // HM, Eq. 4.5
};

// Interest from which the thesis analyses gestures (Sec. 4.3: not "when his
// interest towards the robot is less than High"): where Interest.fcl's High
// (centred on 0.75) overtakes Medium (0.5).
inline constexpr double kHighInterest = 0.625;

// What a cue gets at start-up.
struct CueSetup {
  hal::StereoCalibration calib;
  BodyModel body;
  double fps = 15.0;
  // Where the rule bases and models live ("" for the built-in ones).
  std::string fuzzy_dir;
  std::string models_dir;
  std::string face_method = "cnn";  // learning::FaceMethod: cnn or pca_svm
  Smoothing smoothing;
  // [cues] gate_on_interest: gestures (arms, head motion) count only while
  // the person's interest is High, as in chapter 4; chapter 5 never gates.
  bool gate_on_interest = false;
};

// Whether `p`'s gestures are gated this frame; the interest cue runs first.
inline bool gestures_gated(const CueSetup& setup, const hal::Person& p) noexcept {
  return setup.gate_on_interest && static_cast<double>(p.interest) < kHighInterest;
}

// What every cue sees of one frame: the detection stage's products, valid
// during process() only.
struct CueFrame {
  std::uint64_t sequence = 0;
  const cv::Mat* bgr = nullptr;         // reference image, CV_8UC3
  const cv::Mat* gray = nullptr;        // CV_8UC1
  const cv::Mat* depth = nullptr;       // metres, CV_32FC1, NaN unknown
  const cv::Mat* foreground = nullptr;  // CV_8UC1
  const OcclusionMap* occlusion = nullptr;
  std::span<const FaceReport> faces;  // this frame's candidates, nearest first
};

// One reported person. `slot` indexes the cue's per-person state: stable
// while the track lives, reused (after start()) by the next track.
struct CuePerson {
  int slot = 0;
  const Track* track = nullptr;
  PersonProjection projection{};
  // The published person: the tracker's fields, and those of the cues
  // before this one in the table (a score reads its cues here).
  hal::Person* out = nullptr;
};

class Cue {
 public:
  virtual ~Cue() = default;
  virtual Status init(const CueSetup& setup) = 0;
  virtual void start(int slot) noexcept = 0;
  virtual void process(const CueFrame& frame, const CuePerson& person) noexcept = 0;
  virtual void report(int slot, hal::Person& out) const noexcept = 0;
};

// One line of the table: {"name", &make_cue<CueClass>}.
struct CueEntry {
  std::string_view name;
  std::unique_ptr<Cue> (*create)();
};

template <typename T>
std::unique_ptr<Cue> make_cue() {
  return std::make_unique<T>();
}

}  // namespace rapport::perception::cues
