// People detection (thesis Sec. 3.2.1): from a rectified stereo pair to the
// faces found, each verified by FST1 and FST2 against the projection of a
// person and the occlusion map, and the new people accepted.
//
// Per frame: prepare() (grey, disparity, distance image, background), then
// find_faces() (the trackers' closest-face short-cut reads them), then the
// trackers may draw the people they follow into occlusion() nearest first,
// then detect(). No allocation after the first frame.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/perception/background/background.hpp"
#include "rapport/perception/detection/detection_frame.hpp"
#include "rapport/perception/faces/face_detector.hpp"
#include "rapport/perception/fuzzy/engine.hpp"
#include "rapport/perception/people/occlusion_map.hpp"
#include "rapport/perception/people/person_tests.hpp"
#include "rapport/perception/people/projection.hpp"
#include "rapport/perception/stereo/stereo.hpp"

namespace rapport::perception {

struct DetectionConfig {
  StereoConfig stereo;
  BackgroundConfig background;
  FaceDetectorConfig faces;
  BodyModel body;
  SilhouetteConfig silhouette;
  float alpha1 = 0.6f;  // FST1 pass threshold
  float alpha2 = 0.6f;  // FST2 pass threshold
  // distNewFace: a face this close (3D, metres) to a tracked or just-accepted
  // person is that person, not a new one. Metres rather than pixels so one
  // value serves the whole 0.5-5 m range.
  float dist_new_face_m = 0.5f;
  // People the background learnt (present while it learnt): each frame,
  // after the main search, a second face search of at most this many
  // windows (or what the main search left of faces.max_windows, if more)
  // looks where the mask says background (background_faces.cpp). 0 = off.
  int background_face_windows = 3000;
  // While the robot moves (set_moving) the learnt background no longer lines
  // up with the image: the foreground is then the near field (moving.cpp),
  // what stands out in front of the surfaces around it, nearer than
  // moving_near_m and at least moving_floor_m above the floor (its plane
  // from faces.camera_height_m, a level camera; no floor test when 0).
  float moving_near_m = 5.0f;
  float moving_floor_m = 0.15f;

  Status validate() const;
};

class PeopleDetector {
 public:
  static constexpr int kMaxFaces = perception::kMaxFaces;
  static constexpr int kNearBlock = 16;  // px, the near field's envelope blocks

  // fst1/fst2: the engines from config/fuzzy/FST1.fcl and FST2.fcl.
  Status init(const DetectionConfig& config, const hal::StereoCalibration& calib, fuzzy::Engine fst1,
              fuzzy::Engine fst2);

  // Grey images, disparity, distance image and foreground; clears the
  // occlusion map. left/right: rectified CV_8UC3 of the calibrated size.
  Status prepare(const cv::Mat& left, const cv::Mat& right);

  static constexpr std::uint8_t kFirstNewLabel = perception::kFirstNewLabel;

  // Runs the face detector on the prepared frame (once: later calls return
  // the same faces). The rectangles come largest first.
  std::span<const cv::Rect> find_faces();

  // The robot starts (true) or stops (false) turning or driving; takes
  // effect at the next prepare(). While it moves the background model is
  // neither applied nor adapted and the foreground is the near field; when
  // it stops the model relearns from scratch (learn_frames), the near field
  // standing in until it is ready.
  void set_moving(bool moving) noexcept;
  bool moving() const noexcept { return moving_; }
  ForegroundKind foreground_kind() const noexcept;

  // Tests the faces (finding them first if find_faces() was not called). `tracked`: 3D head positions of the people
  // already tracked (distNewFace). Until the background is learnt no face is
  // accepted (FST1 needs the foreground) but candidates are still reported.
  // On the near field a new person must also stand out in depth from what
  // is beside them (a poster on a near wall does not).
  const DetectionFrame& detect(std::span<const cv::Point3f> tracked = {});

  // detect()'s tests on given inputs: faces (e.g. a find_faces() result kept
  // from this frame) against another distance image, foreground and
  // occlusion map. For evaluations that run several trackers, each with its
  // own occlusion map, on one detector's frames. Overwrites last().
  const DetectionFrame& verify(std::span<const cv::Rect> faces, const cv::Mat& depth, const cv::Mat& foreground,
                               ForegroundKind kind, OcclusionMap& occlusion, std::span<const cv::Point3f> tracked = {});

  const cv::Mat& gray() const noexcept { return gray_right_; }  // the reference image
  const cv::Mat& depth() const noexcept { return stereo_.depth(); }
  // CV_8UC1, 255 = foreground: the background model's, or the near field
  // (foreground_kind()).
  const cv::Mat& foreground() const noexcept {
    return foreground_kind() == ForegroundKind::NearField ? near_field_ : background_.foreground();
  }
  OcclusionMap& occlusion() noexcept { return occlusion_; }
  const OcclusionMap& occlusion() const noexcept { return occlusion_; }
  const StereoMatcher& stereo() const noexcept { return stereo_; }
  const BackgroundModel& background() const noexcept { return background_; }
  const FaceDetector& faces() const noexcept { return faces_; }
  const DetectionConfig& config() const noexcept { return config_; }
  const DetectionFrame& last() const noexcept { return frame_; }

 private:
  void unlearn_background_people() noexcept;
  void hold_forgotten(const PersonProjection& p) noexcept;
  float surface_behind(const PersonProjection& p, float face_z, const cv::Mat& depth) noexcept;
  // Depth margin by which a surface behind must be farther than what stands
  // before it: 0.3 m, or two stereo errors at z.
  static float behind_margin(float z) noexcept { return std::max(0.3f, 2.f * hal::stereo_error_m(z)); }
  void compute_near_field() noexcept;  // moving.cpp

  DetectionConfig config_;
  hal::StereoCalibration calib_;
  StereoMatcher stereo_;
  BackgroundModel background_;
  FaceDetector faces_;
  FaceDetector background_faces_;  // the search where the mask says background
  cv::Mat not_foreground_, depth_foreground_, near_field_;
  // The near field's far envelope: the farthest depth per block, then over
  // each block's neighbourhood (moving.cpp).
  std::vector<float> block_far_, envelope_;
  int blocks_x_ = 0, blocks_y_ = 0;
  double near_fraction_ = 0.0;        // of the image in near_field_
  std::array<float, 1024> behind_{};  // depths sampled beside a person
  OcclusionMap occlusion_;
  PersonTests tests_;
  cv::Mat gray_left_, gray_right_;
  std::array<FaceReport, kMaxFaces> reports_{};
  std::array<cv::Rect, kMaxFaces> rects_{};
  std::array<int, kMaxFaces> neighbours_{};
  std::size_t found_ = 0;
  DetectionFrame frame_{};
  bool prepared_ = false, faces_found_ = false;
  bool moving_ = false, relearning_ = false;
};

}  // namespace rapport::perception
