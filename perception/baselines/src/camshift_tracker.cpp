// CamShift (G. Bradski, 1998; mean shift after Comaniciu et al.) as OpenCV's
// camshift sample runs it: a hue (optionally hue-saturation) histogram of the
// start face, pixels of low saturation or extreme value masked out, the
// back-projection of every frame searched from the last window. It is the
// thesis' "Comaniciu based" comparison (Table 3.4).
//
// The box CamShift converges to is its own notion of the face (the skin blob,
// often with the neck), not the detector's rectangle, so the head anchor is
// taken from the box it converges to on the start frame: frame 0 then reports
// the start's head centre, and later frames the same point of the blob.
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "baselines_internal.hpp"

namespace rapport::perception::baselines {

namespace {

class CamShiftTracker final : public BaselineTracker {
 public:
  explicit CamShiftTracker(const CamShiftConfig& config) : config_(config) {}

  const char* name() const noexcept override { return "camshift"; }

  Status start(const BaselineInputs& in, const cv::Rect& face, cv::Point2f head_px) override {
    started_ = false;
    last_ = {};
    if (!image_ok(in.bgr, CV_8UC3)) return Status::error("camshift: needs the CV_8UC3 reference image");
    const cv::Rect roi = face & cv::Rect({0, 0}, in.bgr->size());
    if (roi.area() <= 0 || !std::isfinite(head_px.x) || !std::isfinite(head_px.y))
      return Status::error("camshift: face rectangle outside the image or non-finite head centre");
    try {
      size_ = in.bgr->size();
      mask_and_hsv(*in.bgr);
      const int channels[] = {0, 1};
      const int sizes[] = {config_.hue_bins, config_.saturation_bins};
      const float hue_range[] = {0.f, 180.f}, sat_range[] = {0.f, 256.f};
      const float* ranges[] = {hue_range, sat_range};
      const cv::Mat hsv_roi = hsv_(roi), mask_roi = mask_(roi);
      cv::calcHist(&hsv_roi, 1, channels, mask_roi, hist_, dims(), sizes, ranges);
      cv::normalize(hist_, hist_, 0, 255, cv::NORM_MINMAX);
      if (cv::countNonZero(mask_roi) == 0) return Status::error("camshift: no pixel of the face has a usable hue");
      window_ = roi;
      cv::Rect box;
      if (!search(box)) return Status::error("camshift: the face's colour does not hold in its own frame");
      anchor_ = HeadAnchor::between(box, head_px);
      last_ = {true, box, head_px};
      started_ = true;
      return Status::ok();
    } catch (const cv::Exception& e) {
      return Status::error(std::string("camshift: ") + e.what());
    }
  }

  BaselineEstimate update(const BaselineInputs& in) override {
    if (!started_ || !image_ok(in.bgr, CV_8UC3, size_)) return {false, last_.face_rect, last_.head_px};
    try {
      mask_and_hsv(*in.bgr);
      cv::Rect box;
      if (!search(box)) {
        // The blob vanished: search again next frame from the last good box.
        window_ = last_.face_rect & cv::Rect({0, 0}, size_);
        return {false, last_.face_rect, last_.head_px};
      }
      last_ = {true, box, anchor_.head(box)};
      return last_;
    } catch (const cv::Exception&) {
      return {false, last_.face_rect, last_.head_px};
    }
  }

 private:
  int dims() const noexcept { return config_.saturation_bins > 1 ? 2 : 1; }

  void mask_and_hsv(const cv::Mat& bgr) {
    cv::cvtColor(bgr, hsv_, cv::COLOR_BGR2HSV);
    cv::inRange(hsv_, cv::Scalar(0, config_.s_min, config_.v_min), cv::Scalar(180, 256, config_.v_max), mask_);
  }

  // One CamShift from window_ on the current hsv_/mask_; false when the
  // window collapsed (nothing of the model's colour left under it).
  bool search(cv::Rect& box) {
    const int channels[] = {0, 1};
    const float hue_range[] = {0.f, 180.f}, sat_range[] = {0.f, 256.f};
    const float* ranges[] = {hue_range, sat_range};
    cv::calcBackProject(&hsv_, 1, channels, hist_, backproject_, ranges);
    cv::bitwise_and(backproject_, mask_, backproject_);
    if (window_.area() <= 0) return false;
    const cv::TermCriteria until(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, config_.max_iterations,
                                 config_.epsilon_px);
    const cv::RotatedRect r = cv::CamShift(backproject_, window_, until);
    if (window_.area() <= 1 || !(r.size.area() > 0.f)) return false;
    box = r.boundingRect();
    return box.area() > 0;
  }

  CamShiftConfig config_;
  cv::Size size_{};
  cv::Mat hsv_, mask_, backproject_, hist_;
  cv::Rect window_{};
  HeadAnchor anchor_{};
  BaselineEstimate last_{};
  bool started_ = false;
};

}  // namespace

std::unique_ptr<BaselineTracker> make_camshift(const CamShiftConfig& config) {
  return std::make_unique<CamShiftTracker>(config);
}

}  // namespace rapport::perception::baselines
