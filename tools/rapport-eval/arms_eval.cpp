#include "arms_eval.hpp"

#include <cmath>

#include "truth.hpp"

namespace rapport::eval {

namespace {

hal::ArmPose expected(hal::ArmState s) noexcept {
  switch (s) {
    case hal::ArmState::Down: return hal::ArmPose::Down;
    case hal::ArmState::Raised: return hal::ArmPose::Raised;
    case hal::ArmState::Extended: return hal::ArmPose::Extended;
    case hal::ArmState::Waving: return hal::ArmPose::Moving;
  }
  return hal::ArmPose::Down;
}

nlohmann::ordered_json fraction(std::int64_t a, std::int64_t b) {
  if (b <= 0) return nullptr;
  return std::round(1000.0 * static_cast<double>(a) / static_cast<double>(b)) / 1000.0;
}

// Whether the camera sees where the arm can be: beside the shoulder, from
// above the head to the hip (the person's left is the camera's +x).
bool arm_in_view(const hal::PersonTruth& t, int side, const hal::StereoCalibration& calib) noexcept {
  const float x = t.head_m[0] + (side == 0 ? 1.f : -1.f) * 0.4f;
  for (float dy : {-0.3f, 0.6f}) {
    const cv::Point3f p(x, t.head_m[1] + dy, t.head_m[2]);
    if (p.z <= 0.f) return false;
    const double u = calib.cx + calib.fx * static_cast<double>(p.x / p.z);
    const double v = calib.cy + calib.fy * static_cast<double>(p.y / p.z);
    if (u < 0 || v < 0 || u > calib.image_size.width - 1 || v > calib.image_size.height - 1) return false;
  }
  return true;
}

}  // namespace

void ArmsCounts::add(const ArmsCounts& o) {
  arms += o.arms;
  right += o.right;
  unoccluded += o.unoccluded;
  unoccluded_right += o.unoccluded_right;
  for (std::size_t t = 0; t < 4; ++t)
    for (std::size_t p = 0; p < 4; ++p) confusion[t][p] += o.confusion[t][p];
}

void score_arms(const hal::People& people, const hal::FrameTruth& truth, const hal::StereoCalibration& calib,
                ArmsCounts& c) {
  for (const hal::Person& p : people.view()) {
    const int i = person_at({p.head_px[0], p.head_px[1]}, truth);
    if (i < 0) continue;
    const hal::PersonTruth& t = truth.people[static_cast<std::size_t>(i)];
    if (!t.in_view || t.distance_m < kArmsNear || t.distance_m >= kArmsFar) continue;
    const hal::ArmState want[2] = {t.left_arm, t.right_arm};
    for (int a = 0; a < 2; ++a) {
      if (!arm_in_view(t, a, calib)) continue;
      const hal::ArmPose w = expected(want[a]);
      const hal::ArmPose got = p.arms[a].state;
      const bool ok = w == got;
      ++c.arms;
      c.right += ok ? 1 : 0;
      if (t.visible_fraction >= kArmsUnoccluded) {
        ++c.unoccluded;
        c.unoccluded_right += ok ? 1 : 0;
      }
      ++c.confusion[static_cast<std::size_t>(w)][static_cast<std::size_t>(got)];
    }
  }
}

void add_json(const ArmsCounts& c, nlohmann::ordered_json& j) {
  j["arm_frames"] = c.arms;
  j["arm_state_accuracy"] = fraction(c.right, c.arms);
  j["arm_state_accuracy_unoccluded"] = fraction(c.unoccluded_right, c.unoccluded);
  j["arm_confusion"] = c.confusion;
}

}  // namespace rapport::eval
