#include "rapport/hal/person.hpp"

namespace rapport::hal {

const char* to_string(ArmPose a) noexcept {
  switch (a) {
    case ArmPose::Down: return "down";
    case ArmPose::Raised: return "raised";
    case ArmPose::Extended: return "extended";
    case ArmPose::Moving: return "moving";
  }
  return "?";
}

const char* to_string(HeadGesture g) noexcept {
  switch (g) {
    case HeadGesture::Shaking: return "shaking";
    case HeadGesture::Still: return "still";
    case HeadGesture::Nodding: return "nodding";
  }
  return "?";
}

const char* to_string(Engagement e) noexcept {
  switch (e) {
    case Engagement::Unknown: return "UNKNOWN";
    case Engagement::Disengaged: return "DISENGAGED";
    case Engagement::Engaging: return "ENGAGING";
    case Engagement::Engaged: return "ENGAGED";
    case Engagement::Disengaging: return "DISENGAGING";
  }
  return "?";
}

}  // namespace rapport::hal
