// Building the per-frame perception from rapportd's configuration: the one
// place that turns [detection], [body] and [tracking] into a PeopleFrame,
// for the daemon and rapport-eval alike.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "rapport/daemon/config.hpp"
#include "rapport/hal/calibration.hpp"
#include "rapport/perception/cues/cue.hpp"
#include "rapport/perception/frame/people_frame.hpp"

namespace rapport::daemon {

perception::PeopleFrameConfig people_frame_config(const DetectionSettings& detection, const TrackingSettings& tracking);

// Loads the rule bases and initialises `people` (see PeopleFrame::init).
Status init_people(perception::PeopleFrame& people, const DetectionSettings& detection,
                   const TrackingSettings& tracking, const CueSettings& cue_settings,
                   const hal::StereoCalibration& calib, std::span<const perception::cues::CueEntry> cues, double fps,
                   perception::PeopleDetector* shared = nullptr);
inline Status init_people(perception::PeopleFrame& people, const Config& c, const hal::StereoCalibration& calib,
                          std::span<const perception::cues::CueEntry> cues) {
  return init_people(people, c.detection, c.tracking, c.cues, calib, cues, c.pipeline.budget.fps);
}

// Whether the rule bases parse, the cascade is readable and the cue models
// load: configuration
// errors, found before anything starts (and by --check-config).
Status check_people_files(const DetectionSettings& settings, bool tracking, const CueSettings& cues);
// The files those checks read, as --check-config lists them ("<built-in>/X.fcl" for compiled-in ones).
std::vector<std::string> people_files(const DetectionSettings& settings, bool tracking, const CueSettings& cues);

}  // namespace rapport::daemon
