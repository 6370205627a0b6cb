#include "rapport/hal/stereo_frame.hpp"

#include "rapport/hal/clock.hpp"

namespace rapport::hal {

Timestamp now() noexcept { return {mono_ns(), wall_ns()}; }

Timestamp arrived_at_wall(std::int64_t wall) noexcept {
  const Timestamp t = now();
  const std::int64_t age = t.wall_ns - wall;
  return (age >= 0 && age < 1'000'000'000) ? Timestamp{t.mono_ns - age, wall} : t;
}

const char* to_string(ArmState s) noexcept {
  switch (s) {
    case ArmState::Down: return "down";
    case ArmState::Raised: return "raised";
    case ArmState::Extended: return "extended";
    case ArmState::Waving: return "waving";
  }
  return "?";
}

const char* to_string(HeadMotion m) noexcept {
  switch (m) {
    case HeadMotion::None: return "none";
    case HeadMotion::Nod: return "nod";
    case HeadMotion::Shake: return "shake";
  }
  return "?";
}

void StereoFrame::allocate(cv::Size size, bool with_truth) {
  left.create(size, CV_8UC3);
  right.create(size, CV_8UC3);
  if (with_truth) truth.depth_m.create(size, CV_32FC1);
}

bool StereoFrame::allocated_for(cv::Size size) const noexcept {
  return left.size() == size && right.size() == size && left.type() == CV_8UC3 && right.type() == CV_8UC3;
}

void StereoFrame::copy_from(const StereoFrame& other) {
  other.left.copyTo(left);
  other.right.copyTo(right);
  sequence = other.sequence;
  capture = other.capture;
  source_id = other.source_id;
  truth.valid = other.truth.valid;
  truth.count = other.truth.count;
  truth.people = other.truth.people;
  truth.camera_pan_deg = other.truth.camera_pan_deg;
  truth.camera_pan_rate_dps = other.truth.camera_pan_rate_dps;
  if (!other.truth.depth_m.empty()) other.truth.depth_m.copyTo(truth.depth_m);
}

}  // namespace rapport::hal
