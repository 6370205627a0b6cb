// The people tracker: the track life cycle around one tracker for up to four
// people: the FLPF (thesis Sec. 3.2.1, Fig. 3.8) or the probabilistic
// tracker (Sec. 3.1, 3D Condensation), chosen in the config.
//
// Per frame, between PeopleDetector::prepare() + find_faces() and detect():
//   begin_frame()   quantises the reference image once (shared HSV bins) and
//                   orders the tracks nearest first;
//   step_next() x n each track in that order: the FLPF step within the
//                   caller's particle budget, then the track's projection is
//                   drawn into the occlusion map, so farther people (and the
//                   new faces FST1 tests) see its pixels as hidden;
//   positions()     the tracked heads, for detect()'s distNewFace test;
//   end_frame()     after detect(): tracks start on accepted faces, tracks
//                   without support for lose_after_frames frames end, two
//                   tracks on one person become one, and at most max_people
//                   stay, the nearest and most visible preferred;
//   reported()      the tracks this frame supported, nearest first.
//
// Pure computation: nothing here allocates, locks or does I/O after init().
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include <opencv2/core.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/person.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/perception/detection/detection_frame.hpp"
#include "rapport/perception/fuzzy/engine.hpp"
#include "rapport/perception/people/occlusion_map.hpp"
#include "rapport/perception/tracking/colour_model.hpp"
#include "rapport/perception/tracking/condensation.hpp"
#include "rapport/perception/tracking/flpf.hpp"
#include "rapport/perception/tracking/track.hpp"

namespace rapport::perception {

struct TrackingConfig {
  static constexpr int kMaxTracks = hal::kMaxPeople;
  enum class Method : std::uint8_t { Flpf, Probabilistic };
  Method method = Method::Flpf;
  FlpfConfig flpf;  // its bins and body serve both methods
  CondensationConfig probabilistic;
  int max_people = kMaxTracks;  // 1..kMaxTracks
  // A frame supports a track when the closest-face short-cut took a detected
  // face, or when the best particle weighs at least support_weight: a person
  // walking out of view or fully hidden gives neither. 8 frames (0.53 s at
  // 15 fps) ride out a crossing's ~0.5 s of a hidden face and end a track
  // that slid onto the background before it costs much (chosen on head RMSE
  // against 5 and 15 frames: rapport-eval track tests/scenarios/track_*.toml,
  // with [tracking] lose_after_frames varied).
  int lose_after_frames = 8;
  float support_weight = 0.3f;
  // The probabilistic tracker's weights are likelihoods relative to its
  // best particle's, on another scale than the fuzzy outputs.
  float probabilistic_support_weight = 0.05f;
  // Two tracks whose heads come closer than this (3D) follow one person: the
  // younger ends. Half distNewFace's default: two real heads are never that
  // close, a track that slid onto a neighbour is.
  float duplicate_m = 0.25f;
  // A new person displaces the least preferred track only when preferred by
  // this factor (visible fraction / distance), so two similar candidates do
  // not take turns.
  float displace_margin = 1.5f;

  Status validate() const;
};

// One track's step this frame, for the caller's accounting.
struct TrackStep {
  int slot = -1;  // index into tracks(); -1: nothing left to step
  int id = 0;
  StepResult result{};
  float occluded_fraction = 0.f;  // of its projection, by whatever stands in front (AmountNonOccluded)
};

// Since init().
struct TrackingTotals {
  std::uint64_t started = 0, ended = 0, merged = 0, displaced = 0, left_view = 0;
  std::uint64_t steps = 0, shortcuts = 0, lost_steps = 0;
};

class PeopleTracker {
 public:
  static constexpr int kMaxTracks = TrackingConfig::kMaxTracks;

  // The FLPF's rule bases (config/fuzzy FSRI, FSFI, FSC, FSPPDI, FSTI).
  Status init(const TrackingConfig& config, const hal::StereoCalibration& calib, FlpfRuleBases rules);

  // bgr: the reference image (CV_8UC3); gray, depth, foreground and the
  // occlusion map as PeopleDetector holds them after prepare(); faces: this
  // frame's detected face rectangles. The views must stay valid until
  // end_frame(). False (no track steps) if an image does not fit.
  bool begin_frame(const cv::Mat& bgr, const cv::Mat& gray, const cv::Mat& depth, const cv::Mat& foreground,
                   OcclusionMap& occlusion, std::span<const cv::Rect> faces) noexcept;
  int pending() const noexcept { return pending_ - next_; }
  // Steps the next-nearest track with at most max_particles particles.
  TrackStep step_next(int max_particles) noexcept;
  // Head centres (3D) of the live tracks, valid until end_frame().
  std::span<const cv::Point3f> positions() noexcept;
  void end_frame(const DetectionFrame& detection) noexcept;

  // Fixed slots; Track::active says which hold a person.
  std::span<const Track> tracks() const noexcept { return tracks_; }
  // After end_frame(): the slots of the people to report, nearest first, and
  // how many. A track is reported when this frame supported it (or it just
  // started); one without support coasts, kept for lose_after_frames frames
  // so the person is found again under the same id, but its position is
  // then a guess and is not reported.
  int reported(std::array<int, kMaxTracks>& slots) const noexcept;
  int active_count() const noexcept;
  float occluded_fraction(int slot) const noexcept { return hidden_[static_cast<std::size_t>(slot)]; }
  const TrackingTotals& totals() const noexcept { return totals_; }
  const TrackingConfig& config() const noexcept { return config_; }
  const FlpfTracker& flpf() const noexcept { return flpf_; }
  int particles() const noexcept;  // per track, of the configured method
  const cv::Mat& bins() const noexcept { return quantiser_.bins(); }

 private:
  void end_track(int slot) noexcept;
  float preference(int slot) const noexcept;
  FrameInputs inputs() const noexcept;

  TrackingConfig config_;
  hal::StereoCalibration calib_;
  FlpfTracker flpf_;
  CondensationTracker probabilistic_;
  HsvQuantiser quantiser_;
  std::array<Track, kMaxTracks> tracks_{};
  std::array<float, kMaxTracks> occluded_{};   // by the tracked people drawn before: the preference's
  std::array<float, kMaxTracks> hidden_{};     // by anyone in front (OcclusionMap::visibility): published
  std::array<int, kMaxTracks> unsupported_{};  // consecutive steps without support
  std::array<int, kMaxTracks> order_{};
  std::array<cv::Point3f, kMaxTracks> positions_{};
  std::array<cv::Rect, kMaxFaces> faces_{};
  std::size_t face_count_ = 0;
  int pending_ = 0, next_ = 0;
  int next_id_ = 1;
  const cv::Mat *gray_ = nullptr, *depth_ = nullptr, *foreground_ = nullptr;
  OcclusionMap* occlusion_ = nullptr;
  TrackingTotals totals_{};
  bool ready_ = false, in_frame_ = false;
};

}  // namespace rapport::perception
