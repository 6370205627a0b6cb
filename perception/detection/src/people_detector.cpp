#include "rapport/perception/detection/people_detector.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace rapport::perception {

namespace {

using Clock = std::chrono::steady_clock;

float ms_since(Clock::time_point& t) noexcept {
  const Clock::time_point now = Clock::now();
  const float ms = std::chrono::duration<float, std::milli>(now - t).count();
  t = now;
  return ms;
}

float distance(const cv::Point3f& a, const cv::Point3f& b) noexcept {
  const cv::Point3f d = a - b;
  return std::sqrt(d.dot(d));
}

}  // namespace

Status DetectionConfig::validate() const {
  if (Status s = stereo.validate(); !s) return Status::error("stereo: " + s.message());
  if (Status s = background.validate(); !s) return Status::error("background: " + s.message());
  if (Status s = faces.validate(); !s) return Status::error("faces: " + s.message());
  if (Status s = body.validate(); !s) return Status::error("body: " + s.message());
  if (Status s = silhouette.validate(); !s) return Status::error("silhouette: " + s.message());
  if (!(alpha1 > 0.f && alpha1 < 1.f) || !(alpha2 > 0.f && alpha2 < 1.f))
    return Status::error("alpha1 and alpha2 must lie in (0, 1)");
  if (!(dist_new_face_m > 0.f && dist_new_face_m < 5.f)) return Status::error("dist_new_face_m must lie in (0, 5)");
  if (background_face_windows < 0) return Status::error("background_face_windows must be >= 0");
  if (!(moving_near_m > 0.f && moving_near_m <= 20.f)) return Status::error("moving_near_m must lie in (0, 20]");
  if (!(moving_floor_m >= 0.f && moving_floor_m < 2.f)) return Status::error("moving_floor_m must lie in [0, 2)");
  return Status::ok();
}

Status PeopleDetector::init(const DetectionConfig& config, const hal::StereoCalibration& calib, fuzzy::Engine fst1,
                            fuzzy::Engine fst2) {
  if (Status s = config.validate(); !s) return s;
  config_ = config;
  calib_ = calib;
  const cv::Size size = calib.image_size;
  if (Status s = stereo_.init(config.stereo, calib, Reference::Right); !s)
    return Status::error("stereo: " + s.message());
  if (Status s = background_.init(config.background, size); !s) return Status::error("background: " + s.message());
  if (Status s = faces_.init(config.faces, size, calib.fx, calib.cy); !s) return Status::error("faces: " + s.message());
  if (config.background_face_windows > 0) {
    FaceDetectorConfig bf = config.faces;
    bf.max_windows = config.background_face_windows;
    bf.resume_rows = true;
    if (Status s = background_faces_.init(bf, size, calib.fx, calib.cy); !s)
      return Status::error("faces: " + s.message());
  }
  not_foreground_.create(size, CV_8UC1);
  depth_foreground_.create(size, CV_8UC1);
  near_field_.create(size, CV_8UC1);
  near_field_.setTo(0);
  blocks_x_ = (size.width + kNearBlock - 1) / kNearBlock;
  blocks_y_ = (size.height + kNearBlock - 1) / kNearBlock;
  block_far_.assign(static_cast<std::size_t>(blocks_x_ * blocks_y_), 0.f);
  envelope_.assign(block_far_.size(), 0.f);
  moving_ = relearning_ = false;
  if (Status s = occlusion_.init(size, config.silhouette, calib); !s) return s;
  if (Status s = tests_.init(std::move(fst1), std::move(fst2), config.alpha1, config.alpha2); !s) return s;
  gray_left_.create(size, CV_8UC1);
  gray_right_.create(size, CV_8UC1);
  frame_ = {};
  prepared_ = false;
  return Status::ok();
}

Status PeopleDetector::prepare(const cv::Mat& left, const cv::Mat& right) {
  prepared_ = false;
  const cv::Size size = calib_.image_size;
  if (left.size() != size || right.size() != size || left.type() != CV_8UC3 || right.type() != CV_8UC3)
    return Status::error("detection: expected two CV_8UC3 images of the calibrated size");
  Clock::time_point t = Clock::now();
  cv::cvtColor(left, gray_left_, cv::COLOR_BGR2GRAY);
  cv::cvtColor(right, gray_right_, cv::COLOR_BGR2GRAY);
  frame_.timings.convert_ms = ms_since(t);
  if (Status s = stereo_.compute(gray_left_, gray_right_); !s) return s;
  frame_.timings.stereo_ms = ms_since(t);
  // While the robot moves the model is left as it is (it no longer lines
  // up, and adapting would learn the sweep); set_moving(false) starts it
  // afresh.
  if (!moving_) {
    if (Status s = background_.apply(right, stereo_.depth()); !s) return s;
    if (background_.ready()) relearning_ = false;
  }
  frame_.foreground = foreground_kind();
  if (frame_.foreground == ForegroundKind::NearField) compute_near_field();
  frame_.foreground_fraction = frame_.foreground == ForegroundKind::NearField ? near_fraction_
                                                                              : background_.foreground_fraction();
  frame_.timings.background_ms = ms_since(t);
  occlusion_.clear();
  prepared_ = true;
  faces_found_ = false;
  found_ = 0;
  frame_.timings.faces_ms = frame_.timings.tests_ms = frame_.timings.background_faces_ms = 0.f;
  frame_.background_faces = frame_.unlearnt = 0;
  return Status::ok();
}

std::span<const cv::Rect> PeopleDetector::find_faces() {
  if (prepared_ && !faces_found_) {
    faces_found_ = true;
    Clock::time_point t = Clock::now();
    // While the background is being learnt the foreground is empty: search
    // everywhere rather than nowhere, so candidates still show.
    const cv::Mat none;
    const std::span<const FaceCandidate> found = faces_.detect(
        gray_right_, stereo_.depth(), foreground_kind() == ForegroundKind::Learning ? none : foreground());
    found_ = std::min(found.size(), rects_.size());
    for (std::size_t i = 0; i < found_; ++i) {
      rects_[i] = found[i].rect;
      neighbours_[i] = found[i].neighbours;
    }
    frame_.timings.faces_ms = ms_since(t);
    unlearn_background_people();
    frame_.timings.background_faces_ms = ms_since(t);
  }
  return {rects_.data(), prepared_ ? found_ : 0};
}

const DetectionFrame& PeopleDetector::detect(std::span<const cv::Point3f> tracked) {
  frame_.faces = {};
  frame_.accepted = 0;
  if (!prepared_) {
    frame_.foreground = foreground_kind();
    frame_.timings.faces_ms = frame_.timings.tests_ms = 0.f;
    return frame_;
  }
  const std::span<const cv::Rect> faces = find_faces();
  prepared_ = false;
  return verify(faces, stereo_.depth(), foreground(), foreground_kind(), occlusion_, tracked);
}

const DetectionFrame& PeopleDetector::verify(std::span<const cv::Rect> faces, const cv::Mat& depth, const cv::Mat& fg,
                                             ForegroundKind kind, OcclusionMap& occlusion,
                                             std::span<const cv::Point3f> tracked) {
  frame_.faces = {};
  frame_.accepted = 0;
  frame_.foreground = kind;
  Clock::time_point t = Clock::now();
  const std::size_t n = std::min(faces.size(), reports_.size());
  // Candidates found by find_faces() keep their neighbour counts.
  const bool ours = faces.data() == rects_.data();
  for (std::size_t i = 0; i < n; ++i) {
    FaceReport& r = reports_[i];
    r = FaceReport{};
    r.rect = faces[i];
    r.neighbours = ours ? neighbours_[i] : 0;
    r.depth_m = face_depth(r.rect, depth);
  }
  // Nearest first, as the occlusion map is drawn; no depth last. The
  // candidates come largest first, which breaks ties deterministically.
  std::sort(reports_.begin(), reports_.begin() + static_cast<std::ptrdiff_t>(n),
            [](const FaceReport& a, const FaceReport& b) {
              if (std::isfinite(a.depth_m) != std::isfinite(b.depth_m)) return std::isfinite(a.depth_m);
              if (a.depth_m != b.depth_m) return a.depth_m < b.depth_m;
              return a.rect.area() > b.rect.area();
            });

  std::uint8_t next_label = kFirstNewLabel;
  for (std::size_t i = 0; i < n; ++i) {
    FaceReport& r = reports_[i];
    if (!std::isfinite(r.depth_m)) continue;  // NoDepth
    r.head_px = head_from_face(r.rect, r.depth_m, config_.body, calib_);
    r.position_m = back_project(r.head_px, head_centre_depth(r.depth_m, config_.body), calib_);
    r.projection = project_person(r.head_px, r.depth_m, config_.body, calib_);
    bool known = false;
    for (const cv::Point3f& p : tracked) known = known || distance(p, r.position_m) < config_.dist_new_face_m;
    for (std::size_t j = 0; j < i; ++j)
      known = known || (reports_[j].outcome == FaceOutcome::Accepted &&
                        distance(reports_[j].position_m, r.position_m) < config_.dist_new_face_m);
    if (known) {
      r.outcome = FaceOutcome::Known;
      hold_forgotten(r.projection);
      continue;
    }
    r.measures = measure_projection(r.projection, r.depth_m, fg, depth, occlusion, kFirstNewLabel,
                                    stereo_.columns_seen(static_cast<double>(r.depth_m)));
    r.verdict = tests_.evaluate(r.measures);
    // The near field holds whatever is near, a wall with a poster too: the
    // person must stand out in depth from what is beside them, a depth
    // shape test, so a failure counts with FST2's.
    const bool flat = kind == ForegroundKind::NearField && r.verdict.passed() &&
                      !std::isfinite(surface_behind(r.projection, r.depth_m, depth));
    if ((r.verdict.passed_fst1 && !r.verdict.passed_fst2) || flat) {
      r.outcome = FaceOutcome::FailedFst2;
    } else if (r.verdict.passed() && kind != ForegroundKind::Learning && next_label <= OcclusionMap::kMaxLabels) {
      r.outcome = FaceOutcome::Accepted;
      hold_forgotten(r.projection);
      r.label = next_label++;
      (void)occlusion.draw(r.label, r.projection, fg, depth);
      ++frame_.accepted;
    } else {
      // FST1 failed, or no foreground yet (the background is being learnt):
      // not a visible person.
      r.outcome = FaceOutcome::FailedFst1;
    }
  }
  frame_.faces = std::span<const FaceReport>(reports_.data(), n);
  frame_.timings.tests_ms = ms_since(t);
  return frame_;
}

}  // namespace rapport::perception
