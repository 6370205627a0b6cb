#include "rapport/perception/cues/face_region.hpp"

#include <cmath>

namespace rapport::perception::cues {

FaceRegion face_region(const CueFrame& frame, const CuePerson& person, const BodyModel& body,
                       const hal::StereoCalibration& calib) noexcept {
  FaceRegion r;
  const Track& t = *person.track;
  const float face_px = t.depth_m > 0.f ? static_cast<float>(calib.fx) * body.face_width_m / t.depth_m : 0.f;
  float best = 0.5f * face_px;
  for (const FaceReport& f : frame.faces) {
    if (f.outcome != FaceOutcome::Accepted && f.outcome != FaceOutcome::Known) continue;
    const float d = std::hypot(f.head_px.x - t.head_px.x, f.head_px.y - t.head_px.y);
    if (d <= best) {
      best = d;
      r.found = &f;
    }
  }
  const cv::Rect box = r.found ? face_from_head(r.found->head_px, r.found->depth_m, body, calib)
                               : face_from_head(t.head_px, t.depth_m, body, calib);
  r.rect = cv::Rect2f(box);
  return r;
}

}  // namespace rapport::perception::cues
