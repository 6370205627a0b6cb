// The projection of a person (thesis Sec. 3.2.1): the head and torso ellipses
// an average standing person would cover in the reference image if their head
// were at a given pixel and depth.
//
// rapport measures disparity in the reference image itself, so the distance
// image shares the reference image's pixels: RP_ri and RP_di are the same
// ellipses, read from the colour and the depth image respectively.
#pragma once

#include <cstdint>

#include <opencv2/core/types.hpp>

#include "rapport/hal/calibration.hpp"
#include "rapport/hal/status.hpp"

namespace rapport::perception {

// Anthropometric sizes, metres (thesis: 20x30 cm head, 40x60 cm torso, 45 cm apart).
struct BodyModel {
  float head_width_m = 0.20f;
  float head_height_m = 0.30f;
  float torso_width_m = 0.40f;
  float torso_height_m = 0.60f;
  float head_to_torso_m = 0.45f;  // head centre to torso centre, straight down
  // The face (brow to chin, face_width_m x face_height_m) is centred this far
  // below the head-ellipse centre: what a track reports as its face_rect.
  float face_below_head_m = 0.045f;
  float face_width_m = 0.17f, face_height_m = 0.21f;
  // A Viola-Jones box sits higher on a face than brow to chin (it spans brow
  // to mouth, square): its centre lies this far below the head centre.
  // Measured on the synthetic world's GENKI faces, whose features sit where
  // a real face has them: the box centre is 0.10 face widths above the brow-
  // to-chin centre (437 detections, median), 0.045 - 0.1 * 0.17 m.
  float detector_box_below_head_m = 0.028f;
  // Front to back of the head: the face the stereo sees is half of it nearer
  // than the head centre.
  float head_depth_m = 0.22f;

  Status validate() const;
};

// The face rectangle (brow to chin) of a head at head_px whose face surface
// is face_depth_m away: the synthetic world's truth convention.
cv::Rect face_from_head(cv::Point2f head_px, float face_depth_m, const BodyModel& body,
                        const hal::StereoCalibration& calib) noexcept;

// An axis-aligned ellipse in pixels.
struct Ellipse {
  cv::Point2f centre{};
  cv::Size2f half_axes{};  // semi-axes (a, b)
};

// One row of an ellipse's pixels: x in [x0, x1), clipped to the image.
struct Span {
  int y = 0, x0 = 0, x1 = 0;
};

// Iterates the pixel rows of an ellipse clipped to an image, top to bottom,
// without allocating: for (Span s : EllipseSpans(e, size)) ...
// A pixel belongs to the ellipse when its centre (integer coordinates, as
// OpenCV and the calibration) lies inside it.
class EllipseSpans {
 public:
  // row_step > 1: only the rows y that are multiples of it.
  EllipseSpans(const Ellipse& e, cv::Size image, int row_step = 1) noexcept;

  class iterator {
   public:
    Span operator*() const noexcept { return span_; }
    iterator& operator++() noexcept;
    bool operator!=(const iterator& o) const noexcept { return span_.y != o.span_.y; }

   private:
    friend class EllipseSpans;
    iterator(const EllipseSpans* owner, int y) noexcept;
    void settle() noexcept;  // skip rows that clip to nothing
    const EllipseSpans* owner_ = nullptr;
    Span span_{};
  };
  iterator begin() const noexcept { return iterator(this, y_begin_); }
  iterator end() const noexcept { return iterator(this, y_end_); }

  // Pixels in the clipped ellipse on the rows walked.
  std::int64_t area() const noexcept;

 private:
  Span row(int y) const noexcept;
  Ellipse e_;
  cv::Size image_;
  int y_begin_ = 0, y_end_ = 0, step_ = 1;
};

struct PersonProjection {
  Ellipse head, torso;
  float depth_m = 0.f;

  // Bounding box of both ellipses (not clipped).
  cv::Rect2f bounds() const noexcept;
};

// The projection for a head centre at `head_px` (reference-image pixel) and
// depth `depth_m` (Z). Assumes the level camera of the robot: the torso is
// below the head in the image by f * head_to_torso / Z.
PersonProjection project_person(cv::Point2f head_px, float depth_m, const BodyModel& body,
                                const hal::StereoCalibration& calib) noexcept;

// The head-centre pixel implied by a face rectangle whose surface is at depth
// face_depth_m; the head centre itself is head_depth_m / 2 farther. Off the
// optical axis the two project a few pixels apart (parallax), which matters
// at the accuracy the trackers aim for.
cv::Point2f head_from_face(const cv::Rect& face, float face_depth_m, const BodyModel& body,
                           const hal::StereoCalibration& calib) noexcept;
inline float head_centre_depth(float face_depth_m, const BodyModel& body) noexcept {
  return face_depth_m + 0.5f * body.head_depth_m;
}

// 3D point (camera frame: x right, y down, z forward) of a pixel at depth Z.
cv::Point3f back_project(cv::Point2f px, float depth_m, const hal::StereoCalibration& calib) noexcept;

}  // namespace rapport::perception
