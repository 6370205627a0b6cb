#include "rapport/perception/people/projection.hpp"

#include <algorithm>
#include <cmath>

namespace rapport::perception {

Status BodyModel::validate() const {
  auto positive = [](float v) { return std::isfinite(v) && v > 0.f && v < 3.f; };
  if (!positive(head_width_m) || !positive(head_height_m) || !positive(torso_width_m) || !positive(torso_height_m) ||
      !positive(head_to_torso_m))
    return Status::error("body sizes must be in (0, 3) m");
  if (!std::isfinite(face_below_head_m) || std::fabs(face_below_head_m) > head_height_m / 2 ||
      !std::isfinite(detector_box_below_head_m) || std::fabs(detector_box_below_head_m) > head_height_m / 2)
    return Status::error("face_below_head_m and detector_box_below_head_m must lie within the head");
  if (!(face_width_m > 0.f && face_width_m <= head_width_m) || !(face_height_m > 0.f && face_height_m <= head_height_m))
    return Status::error("the face must be positive and fit the head");
  if (!std::isfinite(head_depth_m) || head_depth_m < 0.f || head_depth_m > 0.5f)
    return Status::error("head_depth_m must be in [0, 0.5] m");
  return Status::ok();
}

EllipseSpans::EllipseSpans(const Ellipse& e, cv::Size image, int row_step) noexcept
    : e_(e), image_(image), step_(std::max(row_step, 1)) {
  const float a = e.half_axes.width, b = e.half_axes.height;
  if (!(a > 0.f) || !(b > 0.f) || !std::isfinite(e.centre.x) || !std::isfinite(e.centre.y)) {
    y_begin_ = y_end_ = 0;
    return;
  }
  // Rows whose pixel centre lies within [cy - b, cy + b] (OpenCV's
  // convention, as the calibration's: pixel centres at integer coordinates).
  const float top = std::ceil(e.centre.y - b), bottom = std::floor(e.centre.y + b);
  y_begin_ = static_cast<int>(std::clamp(top, 0.f, static_cast<float>(image.height)));
  y_end_ = static_cast<int>(std::clamp(bottom + 1.f, 0.f, static_cast<float>(image.height)));
  if (y_end_ < y_begin_) y_end_ = y_begin_;
  // Sampled rows are the multiples of the step (a grid shared by all
  // ellipses, so the same pixels are read wherever an ellipse lies).
  y_begin_ = std::min((y_begin_ + step_ - 1) / step_ * step_, y_end_);
}

Span EllipseSpans::row(int y) const noexcept {
  const float dy = (static_cast<float>(y) - e_.centre.y) / e_.half_axes.height;
  const float q = 1.f - dy * dy;
  Span s{y, 0, 0};
  if (q < 0.f) return s;
  const float half = e_.half_axes.width * std::sqrt(q);
  const float x0 = std::ceil(e_.centre.x - half), x1 = std::floor(e_.centre.x + half) + 1.f;
  const float w = static_cast<float>(image_.width);
  s.x0 = static_cast<int>(std::clamp(x0, 0.f, w));
  s.x1 = static_cast<int>(std::clamp(x1, 0.f, w));
  if (s.x1 < s.x0) s.x1 = s.x0;
  return s;
}

EllipseSpans::iterator::iterator(const EllipseSpans* owner, int y) noexcept : owner_(owner) {
  span_.y = y;
  settle();
}

void EllipseSpans::iterator::settle() noexcept {
  while (span_.y < owner_->y_end_) {
    span_ = owner_->row(span_.y);
    if (span_.x1 > span_.x0) return;
    span_.y += owner_->step_;
  }
  span_ = Span{owner_->y_end_, 0, 0};
}

EllipseSpans::iterator& EllipseSpans::iterator::operator++() noexcept {
  span_.y += owner_->step_;
  settle();
  return *this;
}

std::int64_t EllipseSpans::area() const noexcept {
  std::int64_t n = 0;
  for (Span s : *this) n += s.x1 - s.x0;
  return n;
}

cv::Rect2f PersonProjection::bounds() const noexcept {
  const float x0 = std::min(head.centre.x - head.half_axes.width, torso.centre.x - torso.half_axes.width);
  const float x1 = std::max(head.centre.x + head.half_axes.width, torso.centre.x + torso.half_axes.width);
  const float y0 = std::min(head.centre.y - head.half_axes.height, torso.centre.y - torso.half_axes.height);
  const float y1 = std::max(head.centre.y + head.half_axes.height, torso.centre.y + torso.half_axes.height);
  return {x0, y0, x1 - x0, y1 - y0};
}

PersonProjection project_person(cv::Point2f head_px, float depth_m, const BodyModel& body,
                                const hal::StereoCalibration& calib) noexcept {
  PersonProjection p;
  p.depth_m = depth_m;
  if (!(depth_m > 0.f)) return p;  // zero-sized ellipses: no pixels
  const float fx = static_cast<float>(calib.fx) / depth_m, fy = static_cast<float>(calib.fy) / depth_m;
  p.head.centre = head_px;
  p.head.half_axes = {0.5f * body.head_width_m * fx, 0.5f * body.head_height_m * fy};
  p.torso.centre = {head_px.x, head_px.y + body.head_to_torso_m * fy};
  p.torso.half_axes = {0.5f * body.torso_width_m * fx, 0.5f * body.torso_height_m * fy};
  return p;
}

cv::Point2f head_from_face(const cv::Rect& face, float face_depth_m, const BodyModel& body,
                           const hal::StereoCalibration& calib) noexcept {
  // x + w/2: the synthetic world's truth rectangles use the same centre.
  const cv::Point2f c(static_cast<float>(face.x) + 0.5f * static_cast<float>(face.width),
                      static_cast<float>(face.y) + 0.5f * static_cast<float>(face.height));
  if (!(face_depth_m > 0.f)) return c;
  // The face centre in 3D, then the head centre behind and above it.
  const cv::Point3f f = back_project(c, face_depth_m, calib);
  const float z = head_centre_depth(face_depth_m, body);
  const auto cx = static_cast<float>(calib.cx), cy = static_cast<float>(calib.cy);
  return {cx + static_cast<float>(calib.fx) * f.x / z,
          cy + static_cast<float>(calib.fy) * (f.y - body.detector_box_below_head_m) / z};
}

cv::Rect face_from_head(cv::Point2f head_px, float face_depth_m, const BodyModel& body,
                        const hal::StereoCalibration& calib) noexcept {
  if (!(face_depth_m > 0.f)) return {};
  const cv::Point3f h = back_project(head_px, head_centre_depth(face_depth_m, body), calib);
  const auto fx = static_cast<float>(calib.fx), fy = static_cast<float>(calib.fy);
  const float cx = static_cast<float>(calib.cx) + fx * h.x / face_depth_m;
  const float cy = static_cast<float>(calib.cy) + fy * (h.y + body.face_below_head_m) / face_depth_m;
  const float w = fx * body.face_width_m / face_depth_m, hh = fy * body.face_height_m / face_depth_m;
  return {static_cast<int>(std::lround(cx - 0.5f * w)), static_cast<int>(std::lround(cy - 0.5f * hh)),
          static_cast<int>(std::lround(w)), static_cast<int>(std::lround(hh))};
}

cv::Point3f back_project(cv::Point2f px, float depth_m, const hal::StereoCalibration& calib) noexcept {
  const float x = (px.x - static_cast<float>(calib.cx)) * depth_m / static_cast<float>(calib.fx);
  const float y = (px.y - static_cast<float>(calib.cy)) * depth_m / static_cast<float>(calib.fy);
  return {x, y, depth_m};
}

}  // namespace rapport::perception
