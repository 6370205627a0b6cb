// One frame's detection result (thesis Sec. 3.2.1): every face candidate
// and what the projection of a person, FST1 and FST2 made of it. Plain,
// trivially copyable data; the trackers and the reports read it without
// the detector.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <type_traits>

#include <opencv2/core/types.hpp>

#include "rapport/perception/people/person_tests.hpp"
#include "rapport/perception/people/projection.hpp"

namespace rapport::perception {

// The most face candidates one frame keeps, nearest first.
inline constexpr int kMaxFaces = 16;
// Occlusion-map labels 1..kFirstNewLabel-1 are the trackers' to draw
// between PeopleDetector::prepare() and detect(); accepted faces take the
// labels after.
inline constexpr std::uint8_t kFirstNewLabel = 9;

enum class FaceOutcome : std::uint8_t {
  Accepted,    // a new person
  Known,       // within dist_new_face_m of a tracked or just-accepted person
  NoDepth,     // no stereo at or near the face: cannot be projected
  FailedFst1,  // VisiblePerson <= alpha1
  FailedFst2,  // SimilarDepth <= alpha2
};
inline constexpr std::size_t kFaceOutcomeCount = 5;
// The outcomes' names, as STATUS and the logs show them; indexed by FaceOutcome.
inline constexpr std::array<const char*, kFaceOutcomeCount> kFaceOutcomeNames = {"accepted", "known", "no_depth",
                                                                                 "fst1", "fst2"};
static_assert(static_cast<std::size_t>(FaceOutcome::FailedFst2) + 1 == kFaceOutcomeCount);
inline const char* to_string(FaceOutcome o) noexcept {
  const auto i = static_cast<std::size_t>(o);
  return i < kFaceOutcomeCount ? kFaceOutcomeNames[i] : "?";
}

// Where a frame's foreground mask comes from (PeopleDetector::foreground()).
enum class ForegroundKind : std::uint8_t {
  Learning,    // the background is being learnt at start: no foreground, nobody is accepted
  Background,  // the background model's
  // The robot moves (PeopleDetector::set_moving), or the model relearns after
  // it moved: the near field, and a new person must stand out in depth.
  NearField,
};
inline constexpr std::array<const char*, 3> kForegroundKindNames = {"learning", "background", "near_field"};
inline const char* to_string(ForegroundKind k) noexcept {
  const auto i = static_cast<std::size_t>(k);
  return i < kForegroundKindNames.size() ? kForegroundKindNames[i] : "?";
}

struct FaceReport {
  cv::Rect rect{};
  int neighbours = 0;
  float depth_m = 0.f;       // Z(DF), NaN for NoDepth
  cv::Point2f head_px{};     // head-ellipse centre
  cv::Point3f position_m{};  // head centre, camera frame
  PersonProjection projection{};
  ProjectionMeasures measures{};
  TestVerdict verdict{};
  FaceOutcome outcome = FaceOutcome::NoDepth;
  std::uint8_t label = 0;  // occlusion-map label when Accepted
};

struct DetectionTimings {
  float convert_ms = 0.f, stereo_ms = 0.f, background_ms = 0.f, faces_ms = 0.f, tests_ms = 0.f;
  float background_faces_ms = 0.f;  // the search for people the background learnt
};

struct DetectionFrame {
  std::span<const FaceReport> faces;  // every candidate, nearest first
  int accepted = 0;
  ForegroundKind foreground = ForegroundKind::Learning;
  double foreground_fraction = 0.0;  // of the image, in the mask `foreground` names
  int background_faces = 0;          // faces found where the mask says background
  int unlearnt = 0;                  // ... of them people the background had learnt, now unlearnt
  DetectionTimings timings{};
};

static_assert(std::is_trivially_copyable_v<FaceReport>);

}  // namespace rapport::perception
