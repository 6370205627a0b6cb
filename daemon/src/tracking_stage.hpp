// The pipeline's tracker slots: wraps perception::PeopleTracker, gives each
// track its BudgetScheduler slot and turns the tracks into PersonReports.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "rapport/daemon/config.hpp"
#include "rapport/daemon/snapshot.hpp"
#include "rapport/perception/people_detector.hpp"
#include "rapport/perception/people_tracker.hpp"
#include "rapport/realtime/budget_scheduler.hpp"

namespace rapport::daemon {

class TrackingStage {
 public:
  // fuzzy_dir: where FSRI, FSFI, FSC, FSPPDI and FSTI.fcl are. Disabled
  // settings make every call a no-op.
  Status init(const TrackingSettings& settings, const std::string& fuzzy_dir, const hal::StereoCalibration& calib);
  bool enabled() const noexcept { return tracker_ != nullptr; }

  // After DetectionStage::prepare(): steps every track, nearest first, each
  // in its tracker slot of `sched` (timed as stage track<slot>) with as many
  // particles as the slot's allowance affords; a cut short is counted.
  void step(perception::PeopleDetector& detector, const cv::Mat& reference_bgr,
            realtime::BudgetScheduler& sched) noexcept;
  // For DetectionStage::finish(): the tracked heads.
  std::span<const cv::Point3f> positions() noexcept;
  // After DetectionStage::finish(): new tracks, ended tracks, the reports.
  void end_frame(const perception::DetectionFrame& detection, std::array<PersonReport, kMaxPeople>& people,
                 std::int32_t& count) noexcept;

  const TrackingTotalsReport& totals() const noexcept { return totals_; }
  const perception::PeopleTracker* tracker() const noexcept { return tracker_.get(); }

 private:
  std::unique_ptr<perception::PeopleTracker> tracker_;
  TrackingTotalsReport totals_{};
  bool stepping_ = false;
  // Cost of one particle, learnt (exponential average of the slots' time per
  // particle evaluated): what the allowance is divided by.
  double ns_per_particle_ = 10'000.0;
};

}  // namespace rapport::daemon
