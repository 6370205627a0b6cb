// What the synthetic world's ground truth says about a frame, in the terms the
// evaluations score: which faces are visible and frontal, where the posters
// are, and which detection belongs to which person.
#pragma once

#include <array>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/drivers/camera/synthetic/scenario.hpp"
#include "rapport/hal/stereo_frame.hpp"
#include "rapport/perception/detection/people_detector.hpp"

namespace rapport::eval {

// A face the detector should find: in view, turned at most 30 degrees away,
// and mostly unoccluded (>= 70% of its rectangle shows the face's depth).
struct FaceTruth {
  int person = -1;  // index into FrameTruth::people
  cv::Rect rect{};
  float distance_m = 0.f;
  bool frontal = false;      // |yaw|, |pitch| <= 30 degrees
  float face_visible = 0.f;  // fraction of the rectangle that is this face
  float in_image = 0.f;      // fraction of the whole face rectangle inside the image
  bool expected() const noexcept { return frontal && face_visible >= 0.7f && in_image >= 0.7f; }
};

std::vector<FaceTruth> faces_in(const hal::FrameTruth& truth, const hal::StereoCalibration& calib);

// Image rectangles of the scenario's face posters (empty if off-screen),
// for the camera panned by pan_deg (+ to its right).
std::vector<cv::Rect> face_poster_rects(const drivers::synthetic::Scenario& sc, const hal::StereoCalibration& calib,
                                        float pan_deg = 0.f);

// rapport-eval plays the robot controller: it tells the detector that the
// robot moves while the scenario's camera pans, as a controller that
// commands the turn would (MOTION, daemon/PROTOCOL.md).
void play_controller(const hal::FrameTruth& truth, perception::PeopleDetector& det) noexcept;

// The truth person a detected rectangle belongs to: the in-view person whose
// face rectangle it overlaps most (IoU >= 0.25, or its centre lies inside the
// truth face), else -1.
int match_person(const cv::Rect& detected, const hal::FrameTruth& truth);

double iou(const cv::Rect& a, const cv::Rect& b) noexcept;

// The truth's head pose as the camera sees it: relative to the line of
// sight from the head to the camera, as GENKI's labels are and as "looking
// at the camera" (class A) means. The scenario's yaw and pitch are in the
// room: a person at the side of the view who faces straight ahead shows the
// camera a face turned by their bearing.
struct SeenPose {
  double yaw_deg, pitch_deg;
};
SeenPose seen_pose(const hal::PersonTruth& t) noexcept;

// The truth person whose head is nearest the pixel, within half its face's
// width (at least kMinMatchPx); -1 if none.
inline constexpr float kMinMatchPx = 6.f;
int person_at(cv::Point2f head_px, const hal::FrameTruth& truth) noexcept;

// Distance bands for the per-band figures, metres: [lo, hi).
struct Band {
  const char* name;
  float lo, hi;
};
inline constexpr std::array<Band, 5> kBands = {
    {{"0.5-1", 0.f, 1.f}, {"1-2", 1.f, 2.f}, {"2-3", 2.f, 3.f}, {"3-4", 3.f, 4.f}, {"4-5+", 4.f, 1e9f}}};
int band_of(float distance_m) noexcept;  // -1 for NaN

}  // namespace rapport::eval
