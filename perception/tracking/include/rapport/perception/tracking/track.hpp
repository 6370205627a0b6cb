// One tracked person: the state the FLPF (thesis Sec. 3.2.1) carries from
// frame to frame. Plain data, fixed size: a pipeline keeps an array of these.
#pragma once

#include <cstdint>

#include <opencv2/core/types.hpp>

#include "rapport/perception/tracking/colour_model.hpp"

namespace rapport::perception {

struct Track {
  int id = 0;
  bool active = false;
  cv::Point2f head_px{};       // head-ellipse centre, PersonPos(t)
  float depth_m = 0.f;         // face-surface depth Z, as FaceReport::depth_m
  cv::Point3f position_m{};    // head centre, camera frame (back_project at head_centre_depth)
  cv::Point3f velocity_mps{};  // of position_m; the probabilistic tracker's state (the FLPF leaves it 0)
  cv::Point2f velocity_px{};   // the FLPF's expected motion of head_px next frame (damped)
  cv::Rect face_rect{};        // the last detection's, or its size scaled by the depth ratio
  ColourHistogram head_model, torso_model;
  float confidence = 0.f;  // the estimate's weight (best particle or pi_0), [0, 1]
  int age_frames = 0;      // steps since start
  int lost_frames = 0;     // consecutive frames without support (PeopleTracker's life cycle writes it)
  std::uint8_t label = 0;  // occlusion-map label, 1..kFirstNewLabel-1
};

}  // namespace rapport::perception
