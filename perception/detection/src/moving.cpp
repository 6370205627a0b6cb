// Detection while the robot turns or drives (issue: a robot that turns). A
// moving camera invalidates any background model, and a PeopleBot turns
// towards the people it talks to. The controller (or an operator) says when
// it moves; the detector then falls back on what needs no model: faces,
// depth, and the near field as the foreground, with a new person required to
// stand out in depth from what is beside them (background_faces.cpp's
// surface_behind, which a poster on a wall fails). When the motion stops
// the model relearns the scene it now sees.
#include <algorithm>
#include <cmath>

#include "rapport/perception/detection/people_detector.hpp"

namespace rapport::perception {

void PeopleDetector::set_moving(bool moving) noexcept {
  if (moving == moving_) return;
  moving_ = moving;
  if (!moving) {
    background_.reset();
    relearning_ = true;
  }
}

ForegroundKind PeopleDetector::foreground_kind() const noexcept {
  if (moving_ || relearning_) return ForegroundKind::NearField;
  return background_.ready() ? ForegroundKind::Background : ForegroundKind::Learning;
}

// What stands out in front of the surfaces around it (Harville's point, the
// background is the farthest depth, taken across the image instead of over
// time): a pixel is in the near field when its depth is valid, nearer than
// moving_near_m, above the floor, and nearer than the farthest depth around
// it by behind_margin -- so a wall, however near, is not, and a person
// before it is. The farthest depth around: per 16 px block, then over the
// blocks within a fifth of the image's width across and two blocks up and
// down, which reaches past the torso of a person at 1.2 m; nearer than that
// a person fills it, and counts by distance alone. A level camera
// camera_height_m high sees the floor at image row v and depth Z where
// (v - cy) Z / fy = camera_height_m; a point is above the floor's band when
// (v - cy) Z < (camera_height_m - moving_floor_m) fy.
void PeopleDetector::compute_near_field() noexcept {
  constexpr float kClose = 1.2f;
  const cv::Mat& depth = stereo_.depth();
  std::fill(block_far_.begin(), block_far_.end(), 0.f);
  for (int y = 0; y < depth.rows; ++y) {
    const float* d = depth.ptr<float>(y);
    float* far = block_far_.data() + static_cast<std::ptrdiff_t>(y / kNearBlock) * blocks_x_;
    for (int x = 0; x < depth.cols; ++x)
      if (d[x] > far[x / kNearBlock]) far[x / kNearBlock] = d[x];  // NaN compares false
  }
  const int reach_x = std::max(1, (depth.cols / 5 + kNearBlock - 1) / kNearBlock), reach_y = 2;
  for (int by = 0; by < blocks_y_; ++by)
    for (int bx = 0; bx < blocks_x_; ++bx) {
      float m = 0.f;
      for (int j = std::max(0, by - reach_y); j <= std::min(blocks_y_ - 1, by + reach_y); ++j)
        for (int i = std::max(0, bx - reach_x); i <= std::min(blocks_x_ - 1, bx + reach_x); ++i)
          m = std::max(m, block_far_[static_cast<std::size_t>(j * blocks_x_ + i)]);
      envelope_[static_cast<std::size_t>(by * blocks_x_ + bx)] = m - behind_margin(m);
    }
  const float near = config_.moving_near_m;
  const float cam_h = config_.faces.camera_height_m;
  const float below = (cam_h - config_.moving_floor_m) * static_cast<float>(calib_.fy);
  const bool floor_test = cam_h > 0.f;
  const auto cy = static_cast<float>(calib_.cy);
  std::size_t count = 0;
  for (int y = 0; y < depth.rows; ++y) {
    const float* d = depth.ptr<float>(y);
    std::uint8_t* m = near_field_.ptr<std::uint8_t>(y);
    const float* before = envelope_.data() + static_cast<std::ptrdiff_t>(y / kNearBlock) * blocks_x_;
    const float dv = static_cast<float>(y) - cy;
    for (int x = 0; x < depth.cols; ++x) {
      const float z = d[x];
      const bool in = z > 0.f && z < near && (!floor_test || dv * z < below) &&  // NaN fails them all
                      (z < kClose || z < before[x / kNearBlock]);
      m[x] = in ? 255 : 0;
      count += in ? 1 : 0;
    }
  }
  near_fraction_ = static_cast<double>(count) / static_cast<double>(depth.total());
}

}  // namespace rapport::perception
