#include "detection_stage.hpp"

#include <cmath>
#include <cstdio>

#include "rapport/fuzzy/fcl.hpp"
#include "rapport/perception/flpf_rule_bases.hpp"

namespace rapport::daemon {

namespace perc = rapport::perception;

static_assert(kFaceOutcomeNames.size() == static_cast<std::size_t>(perc::FaceOutcome::FailedFst2) + 1);
static_assert(static_cast<int>(perc::FaceOutcome::Accepted) == 0 && static_cast<int>(perc::FaceOutcome::Known) == 1 &&
              static_cast<int>(perc::FaceOutcome::NoDepth) == 2 && static_cast<int>(perc::FaceOutcome::FailedFst1) == 3);
static_assert(perc::PeopleDetector::kMaxFaces <= kMaxFaces);

Status check_detection_files(const DetectionSettings& settings, bool tracking) {
  if (!settings.enabled) return Status::ok();
  for (const char* name : {"/FST1.fcl", "/FST2.fcl"})
    if (auto e = fuzzy::load_fcl(settings.fuzzy_dir + name); !e)
      return Status::error("[detection] fuzzy_dir: " + e.message());
  if (tracking)
    if (auto r = perc::load_flpf_rule_bases(settings.fuzzy_dir); !r)
      return Status::error("[detection] fuzzy_dir (the tracker's rule bases): " + r.message());
  if (std::FILE* f = std::fopen(settings.perception.faces.cascade_path.c_str(), "rb")) {
    std::fclose(f);
  } else {
    return Status::error("[detection] cascade: cannot read '" + settings.perception.faces.cascade_path +
                         "' (Debian package opencv-data)");
  }
  return Status::ok();
}

Status DetectionStage::init(const DetectionSettings& settings, const hal::StereoCalibration& calib) {
  detector_.reset();
  totals_ = {};
  if (!settings.enabled) return Status::ok();
  auto fst1 = fuzzy::load_fcl(settings.fuzzy_dir + "/FST1.fcl");
  if (!fst1) return Status::error("[detection] fuzzy_dir: " + fst1.message());
  auto fst2 = fuzzy::load_fcl(settings.fuzzy_dir + "/FST2.fcl");
  if (!fst2) return Status::error("[detection] fuzzy_dir: " + fst2.message());
  auto d = std::make_unique<perc::PeopleDetector>();
  if (Status s = d->init(settings.perception, calib, std::move(fst1.value()), std::move(fst2.value())); !s)
    return Status::error("[detection] " + s.message());
  detector_ = std::move(d);
  totals_.enabled = true;
  return Status::ok();
}

bool DetectionStage::prepare(const hal::StereoFrame& frame) noexcept {
  prepared_ = false;
  if (!detector_) return false;
  ++totals_.frames;
  if (Status s = detector_->prepare(frame.left, frame.right); !s) {
    ++totals_.errors;
    return false;
  }
  (void)detector_->find_faces();
  prepared_ = true;
  return true;
}

void DetectionStage::finish(std::span<const cv::Point3f> tracked, DetectionReport& out) noexcept {
  out = DetectionReport{};
  if (!prepared_) return;
  prepared_ = false;
  const perc::DetectionFrame& d = detector_->detect(tracked);
  out.background_ready = d.background_ready;
  out.accepted = d.accepted;
  out.convert_ms = d.timings.convert_ms;
  out.stereo_ms = d.timings.stereo_ms;
  out.background_ms = d.timings.background_ms;
  out.faces_ms = d.timings.faces_ms;
  out.tests_ms = d.timings.tests_ms;
  out.stereo_density = static_cast<float>(detector_->stereo().density());
  out.foreground_fraction = static_cast<float>(detector_->background().foreground_fraction());
  const std::size_t n = std::min<std::size_t>(d.faces.size(), out.faces.size());
  out.faces_count = static_cast<std::int32_t>(n);
  totals_.faces += n;
  for (std::size_t i = 0; i < n; ++i) {
    const perc::FaceReport& f = d.faces[i];
    FaceVerdictReport& r = out.faces[i];
    r.rect[0] = f.rect.x;
    r.rect[1] = f.rect.y;
    r.rect[2] = f.rect.width;
    r.rect[3] = f.rect.height;
    r.depth_m = f.depth_m;
    r.position_m[0] = f.position_m.x;
    r.position_m[1] = f.position_m.y;
    r.position_m[2] = f.position_m.z;
    r.outcome = static_cast<std::uint8_t>(f.outcome);
    r.foreground = f.measures.foreground_ratio;
    r.stereo = f.measures.stereo_ratio;
    r.non_occluded = f.measures.non_occluded_ratio;
    r.visible_person = f.verdict.visible_person;
    r.average_difference_m = f.measures.average_difference_m;
    r.depth_sd_m = f.measures.depth_sd_m;
    r.similar_depth = f.verdict.similar_depth;
    ++totals_.outcomes[r.outcome];
  }
}

}  // namespace rapport::daemon
