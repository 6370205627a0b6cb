// opencv_contrib's discriminative correlation-filter trackers: CSRT (Lukezic
// et al., "Discriminative Correlation Filter with Channel and Spatial
// Reliability", 2017) and KCF (Henriques et al., 2015), with OpenCV's default
// parameters, started on the detected face rectangle. KCF keeps the start's
// box size; CSRT searches over scales too.
//
// Both allocate inside OpenCV on every update and throw cv::Exception on bad
// input; the exceptions stop here (errors as values).
#include <cmath>
#include <string>

#include <opencv2/tracking.hpp>

#include "baselines_internal.hpp"

namespace rapport::perception::baselines {

namespace {

class OpenCvTracker final : public BaselineTracker {
 public:
  using Factory = cv::Ptr<cv::Tracker> (*)();
  OpenCvTracker(const char* name, Factory factory) : name_(name), factory_(factory) {}

  const char* name() const noexcept override { return name_; }

  Status start(const BaselineInputs& in, const cv::Rect& face, cv::Point2f head_px) override {
    tracker_.reset();
    last_ = {};
    if (!image_ok(in.bgr, CV_8UC3)) return Status::error(std::string(name_) + ": needs the CV_8UC3 reference image");
    if ((face & cv::Rect({0, 0}, in.bgr->size())).area() <= 0 || !std::isfinite(head_px.x) || !std::isfinite(head_px.y))
      return Status::error(std::string(name_) + ": face rectangle outside the image or non-finite head centre");
    try {
      cv::Ptr<cv::Tracker> t = factory_();
      t->init(*in.bgr, face);
      tracker_ = t;
    } catch (const cv::Exception& e) {
      return Status::error(std::string(name_) + ": " + e.what());
    }
    size_ = in.bgr->size();
    anchor_ = HeadAnchor::between(face, head_px);
    last_ = {true, face, head_px};
    return Status::ok();
  }

  BaselineEstimate update(const BaselineInputs& in) override {
    if (!tracker_ || !image_ok(in.bgr, CV_8UC3, size_)) return {false, last_.face_rect, last_.head_px};
    cv::Rect box;
    bool found = false;
    try {
      found = tracker_->update(*in.bgr, box);
    } catch (const cv::Exception&) {
      found = false;
    }
    if (!found || box.width <= 0 || box.height <= 0) return {false, last_.face_rect, last_.head_px};
    last_ = {true, box, anchor_.head(box)};
    return last_;
  }

 private:
  const char* name_;
  Factory factory_;
  cv::Ptr<cv::Tracker> tracker_;
  cv::Size size_{};
  HeadAnchor anchor_{};
  BaselineEstimate last_{};
};

cv::Ptr<cv::Tracker> create_csrt() { return cv::TrackerCSRT::create(); }
cv::Ptr<cv::Tracker> create_kcf() { return cv::TrackerKCF::create(); }

}  // namespace

std::unique_ptr<BaselineTracker> make_csrt() { return std::make_unique<OpenCvTracker>("csrt", create_csrt); }
std::unique_ptr<BaselineTracker> make_kcf() { return std::make_unique<OpenCvTracker>("kcf", create_kcf); }

}  // namespace rapport::perception::baselines
