// The pipeline's Detect stage: wraps perception::PeopleDetector and turns its
// per-frame result into the fixed-size reports the status thread reads.
#pragma once

#include <memory>
#include <span>

#include "rapport/daemon/config.hpp"
#include "rapport/daemon/snapshot.hpp"
#include "rapport/hal/stereo_frame.hpp"
#include "rapport/perception/people_detector.hpp"

namespace rapport::daemon {

// Whether the rule bases parse (the tracker's too when `tracking`) and the
// cascade is readable: configuration errors, found before anything starts
// (and by --check-config).
Status check_detection_files(const DetectionSettings& settings, bool tracking);

class DetectionStage {
 public:
  // Loads FST1.fcl and FST2.fcl from settings.fuzzy_dir and the cascade;
  // allocates every buffer. Disabled settings make run() a no-op.
  Status init(const DetectionSettings& settings, const hal::StereoCalibration& calib);
  bool enabled() const noexcept { return detector_ != nullptr; }

  // One frame (rectified), in two halves around the trackers (thesis Fig.
  // 3.8): prepare() computes depth, foreground and the faces; the trackers
  // step (they read the faces and draw into the occlusion map); finish()
  // tests the faces against the tracked positions and fills `out`. False
  // from prepare() (counted as an error) means finish() reports nothing.
  // No allocation after the first frames.
  bool prepare(const hal::StereoFrame& frame) noexcept;
  void finish(std::span<const cv::Point3f> tracked, DetectionReport& out) noexcept;
  void run(const hal::StereoFrame& frame, DetectionReport& out) noexcept {
    (void)prepare(frame);
    finish({}, out);
  }
  const DetectionTotals& totals() const noexcept { return totals_; }

  perception::PeopleDetector* detector() noexcept { return detector_.get(); }

 private:
  std::unique_ptr<perception::PeopleDetector> detector_;
  DetectionTotals totals_{};
  bool prepared_ = false;
};

}  // namespace rapport::daemon
