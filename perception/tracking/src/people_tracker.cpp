#include "rapport/perception/tracking/people_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace rapport::perception {

namespace {

float distance(const cv::Point3f& a, const cv::Point3f& b) noexcept {
  const cv::Point3f d = a - b;
  return std::sqrt(d.dot(d));
}

}  // namespace

Status TrackingConfig::validate() const {
  if (max_people < 1 || max_people > kMaxTracks)
    return Status::error("tracking: max_people must be in 1.." + std::to_string(kMaxTracks));
  if (lose_after_frames < 1) return Status::error("tracking: lose_after_frames must be >= 1");
  if (!(support_weight >= 0.f && support_weight <= 1.f)) return Status::error("tracking: support_weight in [0, 1]");
  if (!(duplicate_m >= 0.f)) return Status::error("tracking: duplicate_m must be >= 0");
  if (!(displace_margin >= 1.f)) return Status::error("tracking: displace_margin must be >= 1");
  if (!(probabilistic_support_weight >= 0.f && probabilistic_support_weight <= 1.f))
    return Status::error("tracking: probabilistic_support_weight in [0, 1]");
  if (method == Method::Probabilistic)
    if (Status s = probabilistic.validate(); !s) return s;
  return flpf.validate();
}

Status PeopleTracker::init(const TrackingConfig& config, const hal::StereoCalibration& calib, FlpfRuleBases rules) {
  ready_ = false;
  if (Status s = config.validate(); !s) return s;
  config_ = config;
  calib_ = calib;
  if (Status s = flpf_.init(config.flpf, calib, std::move(rules)); !s) return s;
  if (config.method == TrackingConfig::Method::Probabilistic) {
    CondensationConfig pc = config.probabilistic;
    pc.bins = config.flpf.bins;
    pc.body = config.flpf.body;
    if (Status s = probabilistic_.init(pc, calib); !s) return s;
  }
  if (Status s = quantiser_.init(calib.image_size, config.flpf.bins); !s) return s;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    tracks_[i] = Track{};
    tracks_[i].label = static_cast<std::uint8_t>(i + 1);  // below kFirstNewLabel
    tracks_[i].head_model.reset(config.flpf.bins.size());
    tracks_[i].torso_model.reset(config.flpf.bins.size());
  }
  static_assert(kMaxTracks < kFirstNewLabel);
  occluded_.fill(0.f);
  unsupported_.fill(0);
  totals_ = {};
  next_id_ = 1;
  pending_ = next_ = 0;
  in_frame_ = false;
  ready_ = true;
  return Status::ok();
}

FrameInputs PeopleTracker::inputs() const noexcept {
  FrameInputs in;
  in.bins = &quantiser_.bins();
  in.gray = gray_;
  in.depth = depth_;
  in.foreground = foreground_;
  in.occlusion = occlusion_;
  return in;
}

bool PeopleTracker::begin_frame(const cv::Mat& bgr, const cv::Mat& gray, const cv::Mat& depth,
                                const cv::Mat& foreground, OcclusionMap& occlusion,
                                std::span<const cv::Rect> faces) noexcept {
  pending_ = next_ = 0;
  in_frame_ = false;
  if (!ready_ || !quantiser_.quantise(bgr)) return false;
  const cv::Size size = calib_.image_size;
  if (gray.size() != size || depth.size() != size || depth.type() != CV_32FC1 || foreground.size() != size ||
      foreground.type() != CV_8UC1 || occlusion.labels().size() != size)
    return false;
  gray_ = &gray;
  depth_ = &depth;
  foreground_ = &foreground;
  occlusion_ = &occlusion;
  face_count_ = std::min(faces.size(), faces_.size());
  std::copy_n(faces.begin(), face_count_, faces_.begin());
  // Nearest first (Fig. 3.8): each person's step sees the nearer ones drawn.
  for (int i = 0; i < kMaxTracks; ++i)
    if (tracks_[static_cast<std::size_t>(i)].active) order_[static_cast<std::size_t>(pending_++)] = i;
  std::sort(order_.begin(), order_.begin() + pending_, [this](int a, int b) {
    return tracks_[static_cast<std::size_t>(a)].depth_m < tracks_[static_cast<std::size_t>(b)].depth_m;
  });
  if (config_.method == TrackingConfig::Method::Probabilistic) probabilistic_.begin_frame(inputs());
  in_frame_ = true;
  return true;
}

int PeopleTracker::particles() const noexcept {
  return config_.method == TrackingConfig::Method::Probabilistic ? config_.probabilistic.particles
                                                                 : config_.flpf.particles;
}

TrackStep PeopleTracker::step_next(int max_particles) noexcept {
  TrackStep out;
  if (!in_frame_ || next_ >= pending_) return out;
  const int slot = order_[static_cast<std::size_t>(next_++)];
  Track& t = tracks_[static_cast<std::size_t>(slot)];
  const FrameInputs in = inputs();
  out.slot = slot;
  out.id = t.id;
  const std::span<const cv::Rect> faces(faces_.data(), face_count_);
  const bool flpf = config_.method == TrackingConfig::Method::Flpf;
  out.result = flpf ? flpf_.step(t, in, faces, max_particles) : probabilistic_.step(t, in, faces, max_particles);
  const float support = flpf ? config_.support_weight : config_.probabilistic_support_weight;
  const bool supported = out.result.shortcut ||
                         (out.result.valid && !out.result.lost && out.result.best_weight >= support);
  // The trackers report a step whose weights were all zero (StepResult::lost);
  // frames without support are counted here, across steps, and only here.
  int& unsupported = unsupported_[static_cast<std::size_t>(slot)];
  unsupported = supported ? 0 : unsupported + 1;
  t.lost_frames = unsupported;
  ++totals_.steps;
  if (out.result.shortcut) ++totals_.shortcuts;
  if (!supported) ++totals_.lost_steps;
  const PersonProjection p = project_person(t.head_px, t.depth_m, config_.flpf.body, calib_);
  // The published AmountNonOccluded counts whatever stands in front; the
  // preference only the people tracked, as the fill draws them.
  const OcclusionMap::Visibility v = occlusion_->visibility(p, *depth_);
  out.occluded_fraction = 1.f - v.unhidden;
  hidden_[static_cast<std::size_t>(slot)] = out.occluded_fraction;
  occluded_[static_cast<std::size_t>(slot)] = 1.f - v.unclaimed;
  (void)occlusion_->draw(t.label, p, *foreground_, *depth_);
  return out;
}

int PeopleTracker::reported(std::array<int, kMaxTracks>& slots) const noexcept {
  int n = 0;
  for (int i = 0; i < kMaxTracks; ++i) {
    const Track& t = tracks_[static_cast<std::size_t>(i)];
    if (t.active && t.lost_frames == 0) slots[static_cast<std::size_t>(n++)] = i;
  }
  std::sort(slots.begin(), slots.begin() + n, [this](int a, int b) {
    return tracks_[static_cast<std::size_t>(a)].depth_m < tracks_[static_cast<std::size_t>(b)].depth_m;
  });
  return n;
}

std::span<const cv::Point3f> PeopleTracker::positions() noexcept {
  std::size_t n = 0;
  for (const Track& t : tracks_)
    if (t.active) positions_[n++] = t.position_m;
  return {positions_.data(), n};
}

int PeopleTracker::active_count() const noexcept {
  return static_cast<int>(std::count_if(tracks_.begin(), tracks_.end(), [](const Track& t) { return t.active; }));
}

void PeopleTracker::end_track(int slot) noexcept {
  Track& t = tracks_[static_cast<std::size_t>(slot)];
  t.active = false;
  t.id = 0;
  occluded_[static_cast<std::size_t>(slot)] = 0.f;
  hidden_[static_cast<std::size_t>(slot)] = 0.f;
  ++totals_.ended;
}

// Nearest and most visible first: what the robot can best interact with.
float PeopleTracker::preference(int slot) const noexcept {
  const Track& t = tracks_[static_cast<std::size_t>(slot)];
  const float visible = 1.f - occluded_[static_cast<std::size_t>(slot)];
  return visible / std::max(t.depth_m, 0.1f);
}

void PeopleTracker::end_frame(const DetectionFrame& detection) noexcept {
  if (!in_frame_) return;
  in_frame_ = false;
  const cv::Size size = calib_.image_size;
  // Tracks without support end; so do heads that left the image (their
  // particles would only weigh the border).
  for (int i = 0; i < kMaxTracks; ++i) {
    Track& t = tracks_[static_cast<std::size_t>(i)];
    if (!t.active) continue;
    const float margin = 0.5f * static_cast<float>(t.face_rect.width);
    const bool outside = t.head_px.x < -margin || t.head_px.y < -margin ||
                         t.head_px.x > static_cast<float>(size.width) + margin ||
                         t.head_px.y > static_cast<float>(size.height) + margin;
    if (outside) ++totals_.left_view;
    if (outside || t.lost_frames >= config_.lose_after_frames) end_track(i);
  }
  // One person, one track: of two that met, the established one stays.
  for (int i = 0; i < kMaxTracks; ++i)
    for (int j = i + 1; j < kMaxTracks; ++j) {
      Track &a = tracks_[static_cast<std::size_t>(i)], &b = tracks_[static_cast<std::size_t>(j)];
      if (!a.active || !b.active || distance(a.position_m, b.position_m) >= config_.duplicate_m) continue;
      end_track(a.age_frames < b.age_frames ? i : j);
      ++totals_.merged;
    }
  // New people, nearest first as the detector lists them.
  const FrameInputs in = inputs();
  for (const FaceReport& f : detection.faces) {
    if (f.outcome != FaceOutcome::Accepted) continue;
    // The detector's distNewFace test makes this rare; the life cycle keeps
    // its promise of one track per person without relying on it.
    const cv::Point3f at = back_project(head_from_face(f.rect, f.depth_m, config_.flpf.body, calib_),
                                        head_centre_depth(f.depth_m, config_.flpf.body), calib_);
    bool taken = false;
    for (const Track& t : tracks_) taken = taken || (t.active && distance(t.position_m, at) < config_.duplicate_m);
    if (taken) {
      ++totals_.merged;
      continue;
    }
    int slot = -1;
    if (active_count() < config_.max_people) {
      for (int i = 0; i < kMaxTracks && slot < 0; ++i)
        if (!tracks_[static_cast<std::size_t>(i)].active) slot = i;
    } else {
      int worst = -1;
      for (int i = 0; i < kMaxTracks; ++i)
        if (tracks_[static_cast<std::size_t>(i)].active && (worst < 0 || preference(i) < preference(worst))) worst = i;
      const float candidate = f.measures.non_occluded_ratio / std::max(f.depth_m, 0.1f);
      if (worst >= 0 && candidate > config_.displace_margin * preference(worst)) {
        end_track(worst);
        ++totals_.displaced;
        slot = worst;
      }
    }
    if (slot < 0) continue;
    Track& t = tracks_[static_cast<std::size_t>(slot)];
    // The detector drew the new person into the map under its own label:
    // those pixels are the new track's, and its models are learnt from them.
    if (config_.method == TrackingConfig::Method::Flpf) flpf_.start(t, f.rect, f.depth_m, in, f.label);
    else probabilistic_.start(t, f.rect, f.depth_m, in, f.label);
    if (!t.active) continue;
    t.id = next_id_++;
    unsupported_[static_cast<std::size_t>(slot)] = 0;
    occluded_[static_cast<std::size_t>(slot)] = 1.f - f.measures.non_occluded_ratio;
    hidden_[static_cast<std::size_t>(slot)] = occluded_[static_cast<std::size_t>(slot)];
    ++totals_.started;
  }
}

}  // namespace rapport::perception
