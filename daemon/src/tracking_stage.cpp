#include "tracking_stage.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "rapport/fuzzy/fcl.hpp"

namespace rapport::daemon {

namespace perc = rapport::perception;
namespace rt = rapport::realtime;

static_assert(perc::PeopleTracker::kMaxTracks == kMaxPeople);
static_assert(perc::PeopleTracker::kMaxTracks == rt::kTrackerSlots);

Status TrackingStage::init(const TrackingSettings& settings, const std::string& fuzzy_dir,
                           const hal::StereoCalibration& calib) {
  tracker_.reset();
  totals_ = {};
  if (!settings.enabled) return Status::ok();
  auto rules = perc::load_flpf_rule_bases(fuzzy_dir);
  if (!rules) return Status::error("[tracking] " + rules.message());
  auto t = std::make_unique<perc::PeopleTracker>();
  if (Status s = t->init(settings.perception, calib, std::move(rules.value())); !s)
    return Status::error("[tracking] " + s.message());
  tracker_ = std::move(t);
  totals_.enabled = true;
  return Status::ok();
}

void TrackingStage::step(perc::PeopleDetector& detector, const cv::Mat& reference_bgr,
                         rt::BudgetScheduler& sched) noexcept {
  stepping_ = false;
  if (!tracker_) return;
  if (!tracker_->begin_frame(reference_bgr, detector.gray(), detector.depth(), detector.foreground(),
                             detector.occlusion(), detector.find_faces()))
    return;
  stepping_ = true;
  const int wanted = tracker_->particles();
  for (int k = 0; tracker_->pending() > 0; ++k) {
    rt::TrackerAllowance allowance = sched.tracker_slot(k);
    rt::StageTimer timer = sched.stage(rt::tracker_stage(k));
    const auto affordable = allowance.units_affordable(static_cast<std::int64_t>(ns_per_particle_));
    const int budget = static_cast<int>(std::clamp<std::int64_t>(affordable, 1, wanted));
    const perc::TrackStep st = tracker_->step_next(budget);
    const std::int64_t ns = timer.stop();
    if (!st.result.valid) continue;
    if (!st.result.shortcut && budget < wanted) {
      allowance.note_cut();
      ++totals_.budget_cuts;
    }
    if (st.result.evaluated > 0) {
      // Per particle, the step's fixed costs (model update, drawing) included:
      // an overestimate, so the budget errs on the safe side.
      const double per = static_cast<double>(ns) / st.result.evaluated;
      ns_per_particle_ = 0.9 * ns_per_particle_ + 0.1 * per;
    }
  }
}

std::span<const cv::Point3f> TrackingStage::positions() noexcept {
  return tracker_ ? tracker_->positions() : std::span<const cv::Point3f>();
}

void TrackingStage::end_frame(const perc::DetectionFrame& detection, std::array<PersonReport, kMaxPeople>& people,
                              std::int32_t& count) noexcept {
  count = 0;
  if (!tracker_) return;
  if (stepping_) tracker_->end_frame(detection);
  stepping_ = false;
  const perc::TrackingTotals& t = tracker_->totals();
  totals_.started = t.started;
  totals_.ended = t.ended;
  totals_.merged = t.merged;
  totals_.displaced = t.displaced;
  totals_.left_view = t.left_view;
  totals_.steps = t.steps;
  totals_.shortcuts = t.shortcuts;
  totals_.unsupported = t.lost_steps;
  // Nearest first; a coasting track (no support this frame) is not shown.
  std::array<int, perc::PeopleTracker::kMaxTracks> order{};
  const int n = tracker_->reported(order);
  const std::span<const perc::Track> tracks = tracker_->tracks();
  for (int k = 0; k < n; ++k) {
    const int slot = order[static_cast<std::size_t>(k)];
    const perc::Track& tr = tracks[static_cast<std::size_t>(slot)];
    PersonReport& p = people[static_cast<std::size_t>(k)];
    p = PersonReport{};
    p.id = tr.id;
    p.head_px[0] = tr.head_px.x;
    p.head_px[1] = tr.head_px.y;
    p.face_rect[0] = tr.face_rect.x;
    p.face_rect[1] = tr.face_rect.y;
    p.face_rect[2] = tr.face_rect.width;
    p.face_rect[3] = tr.face_rect.height;
    p.position_m[0] = tr.position_m.x;
    p.position_m[1] = tr.position_m.y;
    p.position_m[2] = tr.position_m.z;
    p.distance_m = std::sqrt(tr.position_m.dot(tr.position_m));
    // The camera looks along the robot's heading: bearing in the floor
    // plane, + to the right (camera x).
    p.angle_deg = static_cast<float>(std::atan2(tr.position_m.x, tr.position_m.z) * (180.f / static_cast<float>(M_PI)));
    p.confidence = tr.confidence;
    p.occluded_fraction = tracker_->occluded_fraction(slot);
    p.age_frames = static_cast<std::uint32_t>(std::max(tr.age_frames, 0));
  }
  count = n;
}

}  // namespace rapport::daemon
