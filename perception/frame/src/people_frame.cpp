#include "rapport/perception/frame/people_frame.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rapport/hal/clock.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"

namespace rapport::perception {

using Part = FrameBudget::Part;

Result<PeopleRuleBases> load_people_rule_bases(const std::string& dir) {
  using R = Result<PeopleRuleBases>;
  auto fst1 = fuzzy::load_rule_base(dir, "FST1");
  if (!fst1) return R::error(fst1.message());
  auto fst2 = fuzzy::load_rule_base(dir, "FST2");
  if (!fst2) return R::error(fst2.message());
  auto flpf = load_flpf_rule_bases(dir);
  if (!flpf) return R::error(flpf.message());
  return PeopleRuleBases{std::move(fst1.value()), std::move(fst2.value()), std::move(flpf.value())};
}

void UnboundedBudget::begin(Part, int) noexcept { start_ns_ = hal::mono_ns(); }
std::int64_t UnboundedBudget::end(Part part, int) noexcept {
  const std::int64_t ns = hal::mono_ns() - start_ns_;
  last_ns_[static_cast<std::size_t>(part)] = ns;
  return ns;
}
std::int64_t UnboundedBudget::now_ns() const noexcept { return hal::mono_ns(); }

PeopleFrame::PeopleFrame() = default;
PeopleFrame::~PeopleFrame() = default;

Status PeopleFrame::init(const PeopleFrameConfig& config, const hal::StereoCalibration& calib,
                         std::optional<PeopleRuleBases> rules, std::span<const cues::CueEntry> cues,
                         const cues::CueSetup& cue_setup, PeopleDetector* shared) {
  owned_.reset();
  detector_ = nullptr;
  tracking_ = false;
  cue_count_ = 0;
  totals_ = {};
  result_ = {};
  calib_ = calib;
  body_ = config.detector.body;
  if (!config.detection) return Status::ok();
  if (!rules) return Status::error("detection: no rule bases");
  if (shared) {
    detector_ = shared;
  } else {
    owned_ = std::make_unique<PeopleDetector>();
    if (Status s = owned_->init(config.detector, calib, std::move(rules->fst1), std::move(rules->fst2)); !s)
      return Status::error("detection: " + s.message());
    detector_ = owned_.get();
  }
  // An owned detector's own map, which its prepare() clears; beside a
  // shared detector, a map of this frame's own.
  if (shared) {
    if (Status s = own_occlusion_.init(calib.image_size, config.detector.silhouette, calib); !s) return s;
    occlusion_ = &own_occlusion_;
  } else {
    occlusion_ = &detector_->occlusion();
  }
  if (config.tracking) {
    if (Status s = tracker_.init(config.tracker, calib, std::move(rules->flpf)); !s)
      return Status::error("tracking: " + s.message());
    tracking_ = true;
  }
  if (cues.size() > kMaxCues) return Status::error("cues: more than " + std::to_string(kMaxCues) + " in the table");
  for (const cues::CueEntry& e : cues) {
    std::unique_ptr<cues::Cue> c = e.create();
    if (Status s = c->init(cue_setup); !s) return Status::error("cue " + std::string(e.name) + ": " + s.message());
    cues_[cue_count_++] = std::move(c);
  }
  cue_cost_ns_.fill(0);
  slot_ids_.fill(0);
  return Status::ok();
}

const FrameResult& PeopleFrame::run(const hal::StereoFrame& frame, FrameBudget& budget) noexcept {
  result_.detected = false;
  result_.detection = {};
  result_.people.count = 0;
  if (!detector_) return result_;
  ++totals_.frames;
  budget.begin(Part::Detect, 0);
  const bool prepared = static_cast<bool>(detector_->prepare(frame.left, frame.right));
  const std::span<const cv::Rect> faces = prepared ? detector_->find_faces() : std::span<const cv::Rect>();
  budget.end(Part::Detect, 0);
  if (!prepared) {
    ++totals_.errors;
    return result_;
  }
  return run_after_detection(frame, faces, budget);
}

const FrameResult& PeopleFrame::run_after_detection(const hal::StereoFrame& frame, std::span<const cv::Rect> faces,
                                                    FrameBudget& budget) noexcept {
  result_.people.count = 0;
  if (!detector_) return result_;
  PeopleDetector& det = *detector_;
  if (occlusion_ == &own_occlusion_) occlusion_->clear();
  // The colour quantisation of begin_frame() belongs to no tracker slot:
  // it is timed with the frame only.
  const bool stepping = tracking_ && tracker_.begin_frame(frame.right, det.gray(), det.depth(), det.foreground(),
                                                          *occlusion_, faces);
  if (stepping) step_tracks(budget);
  budget.begin(Part::Detect, 1);
  const std::span<const cv::Point3f> tracked = tracking_ ? tracker_.positions() : std::span<const cv::Point3f>();
  const DetectionFrame& d = det.verify(faces, det.depth(), det.foreground(), det.foreground_kind(), *occlusion_,
                                       tracked);
  if (stepping) tracker_.end_frame(d);
  count(d);
  result_.detection = d;
  result_.detected = true;
  publish_people();
  budget.end(Part::Detect, 1);
  run_cues(frame, budget);
  return result_;
}

void PeopleFrame::step_tracks(FrameBudget& budget) noexcept {
  const int wanted = tracker_.particles();
  for (int k = 0; tracker_.pending() > 0; ++k) {
    budget.begin(Part::Track, k);
    const std::int64_t per = static_cast<std::int64_t>(ns_per_particle_);
    const std::int64_t left = std::max<std::int64_t>(budget.remaining_ns(), 0);
    const std::int64_t affordable = per > 0 ? left / per : (left > 0 ? std::numeric_limits<std::int64_t>::max() : 0);
    const int particles = static_cast<int>(std::clamp<std::int64_t>(affordable, 1, wanted));
    const TrackStep st = tracker_.step_next(particles);
    const std::int64_t ns = budget.end(Part::Track, k);
    if (!st.result.valid) continue;
    if (!st.result.shortcut && particles < wanted) {
      budget.note_cut();
      ++totals_.particle_cuts;
    }
    if (st.result.evaluated > 0) {
      // Per particle, the step's fixed costs (model update, drawing) included:
      // an overestimate, so the budget errs on the safe side.
      const double per_particle = static_cast<double>(ns) / st.result.evaluated;
      ns_per_particle_ = 0.9 * ns_per_particle_ + 0.1 * per_particle;
    }
  }
}

void PeopleFrame::count(const DetectionFrame& d) noexcept {
  totals_.faces += d.faces.size();
  totals_.unlearnt += static_cast<std::uint64_t>(d.unlearnt);
  for (const FaceReport& f : d.faces) ++totals_.outcomes[static_cast<std::size_t>(f.outcome)];
  if (tracking_) totals_.tracking = tracker_.totals();
}

void PeopleFrame::publish_people() noexcept {
  hal::People& out = result_.people;
  out.count = 0;
  if (!tracking_) return;
  std::array<int, PeopleTracker::kMaxTracks> order{};
  const int n = tracker_.reported(order);
  const std::span<const Track> tracks = tracker_.tracks();
  for (int k = 0; k < n; ++k) {
    const int slot = order[static_cast<std::size_t>(k)];
    reported_slots_[static_cast<std::size_t>(k)] = slot;
    const Track& tr = tracks[static_cast<std::size_t>(slot)];
    hal::Person& p = out.person[static_cast<std::size_t>(k)];
    p = hal::Person{};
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
    p.occluded_fraction = tracker_.occluded_fraction(slot);
    p.age_frames = static_cast<std::uint32_t>(std::max(tr.age_frames, 0));
  }
  out.count = n;
}

void PeopleFrame::run_cues(const hal::StereoFrame& frame, FrameBudget& budget) noexcept {
  budget.begin(Part::Cues, 0);
  const PeopleDetector& det = *detector_;
  cues::CueFrame cf;
  cf.sequence = frame.sequence;
  cf.bgr = &frame.right;
  cf.gray = &det.gray();
  cf.depth = &det.depth();
  cf.foreground = &det.foreground();
  cf.occlusion = occlusion_;
  cf.faces = result_.detection.faces;
  const std::span<const Track> tracks = tracking_ ? tracker_.tracks() : std::span<const Track>();
  for (int k = 0; k < result_.people.count && cue_count_ > 0; ++k) {
    const int slot = reported_slots_[static_cast<std::size_t>(k)];
    const Track& tr = tracks[static_cast<std::size_t>(slot)];
    if (slot_ids_[static_cast<std::size_t>(slot)] != tr.id) {  // a new track took the slot
      slot_ids_[static_cast<std::size_t>(slot)] = tr.id;
      for (std::size_t c = 0; c < cue_count_; ++c) cues_[c]->start(slot);
    }
    cues::CuePerson person;
    person.slot = slot;
    person.track = &tr;
    person.projection = project_person(tr.head_px, tr.depth_m, body_, calib_);
    person.out = &result_.people.person[static_cast<std::size_t>(k)];
    for (std::size_t c = 0; c < cue_count_; ++c) {
      // Run a cue only when its recent cost still fits: a cue that cannot
      // finish is skipped and counted, and reports what it last knew.
      std::int64_t& cost = cue_cost_ns_[c];
      if (budget.remaining_ns() < cost) {
        budget.note_cut();
        ++totals_.cue_skips;
        // A skipped cue's estimate eases, so that a cue that was slow for a
        // while is tried again now and then rather than never.
        cost -= cost / 32;
      } else {
        const std::int64_t t0 = budget.now_ns();
        cues_[c]->process(cf, person);
        const std::int64_t ns = budget.now_ns() - t0;
        // Quick to rise, slow to fall, so a cue that has become slow is
        // soon skipped; but one run at most doubles the estimate, so a
        // single spike (the thread preempted) does not skip a cheap cue.
        cost = ns > cost ? (cost > 0 ? std::min(ns, 2 * cost) : ns) : cost - (cost - ns) / 8;
        ++totals_.cue_runs;
      }
      cues_[c]->report(slot, *person.out);
    }
  }
  budget.end(Part::Cues, 0);
}

}  // namespace rapport::perception
