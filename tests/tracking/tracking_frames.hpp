// Synthetic frames for the colour-model tests and benchmark: a scenario
// rendered at 320x240 or 640x480 (same field of view), with the truth
// foreground (true depth off the empty room's by more than 5 cm). No GoogleTest
// here, so the benchmark can use it too.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/hal/stereo_frame.hpp"
#include "rapport/perception/faces/face_detector.hpp"
#include "rapport/perception/people/projection.hpp"
#include "rapport/perception/tracking/colour_model.hpp"
#include "rapport/perception/tracking/flpf.hpp"

namespace rapport::test {

struct TrackingFrame {
  hal::StereoFrame frame;
  cv::Mat foreground;  // CV_8UC1 0/255
  hal::StereoCalibration calib;
  std::string error;  // empty on success
};

inline TrackingFrame render_tracking_frame(const std::string& toml, int width, std::uint64_t index = 0) {
  using namespace rapport::drivers::synthetic;
  TrackingFrame w;
  auto sc = parse_scenario(toml, "tracking.toml", ".");
  if (!sc) {
    w.error = sc.message();
    return w;
  }
  Scenario s = sc.value();
  s.camera.width = width;
  s.camera.height = width * 3 / 4;
  s.camera.focal_px = 400.0 * width / 320.0;
  Scenario empty_sc = s;
  empty_sc.people.clear();
  SyntheticOptions opt;
  opt.pacing = Pacing::AsFastAsPossible;
  SyntheticSource src(s, opt), bg(empty_sc, opt);
  hal::StereoFrame empty;
  if (Status st = src.open(); !st) w.error = st.message();
  if (Status st = bg.open(); !st) w.error = st.message();
  if (!w.error.empty()) return w;
  w.calib = src.calibration();
  w.frame.allocate(w.calib.image_size, true);
  empty.allocate(w.calib.image_size, true);
  if (src.render(index, w.frame) != hal::GrabStatus::Ok || bg.render(index, empty) != hal::GrabStatus::Ok) {
    w.error = "render failed";
    return w;
  }
  w.foreground.create(w.calib.image_size, CV_8UC1);
  for (int y = 0; y < w.foreground.rows; ++y)
    for (int x = 0; x < w.foreground.cols; ++x) {
      const float a = w.frame.truth.depth_m.at<float>(y, x), b = empty.truth.depth_m.at<float>(y, x);
      w.foreground.at<std::uint8_t>(y, x) = std::isfinite(a) && !(std::fabs(a - b) <= 0.05f) ? 255 : 0;
    }
  return w;
}

// Two people 1.1 m apart, red and green shirts, walking slowly apart-to-closer
// over 2 s (frame 15 is 1 s in); neither occludes the other.
inline const char* kTwoShirts = R"([scenario]
loop = false
duration_s = 2.0
[[person]]
id = 1
shirt_color = [190, 40, 40]
path = [[0.0, -0.55, 2.0], [2.0, -0.35, 2.4]]
[[person]]
id = 2
shirt_color = [40, 150, 70]
path = [[0.0, 0.55, 2.2], [2.0, 0.35, 2.0]]
)";

// one_person_walk.toml: 5 m -> 0.7 m over 12 s, faces procedural.
inline const char* kWalk = R"([scenario]
fps = 15.0
duration_s = 30.0
loop = true
seed = 11
[camera]
height_m = 1.4
[faces]
source = "procedural"
[[person]]
id = 1
skin_tone = 2
head_height_m = 1.55
shirt_color = [50, 120, 60]
path = [[0.0, 0.0, 5.0], [12.0, 0.0, 0.7], [15.0, 0.0, 0.7], [27.0, 0.0, 5.0], [30.0, 0.0, 5.0]]
)";

// The near, shorter one (red, 2 m) walks right while the far, taller one
// (blue, 3 m) walks left; they pass at ~3.3 s (frame 50), the near head and
// torso covering the far torso and the lower part of its head.
inline const char* kPassing = R"([scenario]
fps = 15.0
duration_s = 8.0
loop = false
seed = 5
[faces]
source = "procedural"
[[person]]
id = 1
skin_tone = 1
head_height_m = 1.45
shirt_color = [200, 50, 40]
path = [[0.0, -0.7, 2.0], [6.7, 0.7, 2.0]]
[[person]]
id = 2
skin_tone = 3
head_height_m = 1.92
shirt_color = [40, 60, 200]
path = [[0.0, 0.9, 3.0], [6.7, -0.9, 3.0]]
)";

// A scenario rendered frame by frame (sources kept open), with the truth
// foreground (true depth off the empty room's by more than 5 cm), the grey
// reference image and the HSV bin image: truth depth and foreground stand in
// for stereo and background subtraction, so errors measured are the tracker's.
class Sequence {
 public:
  explicit Sequence(const std::string& toml) {
    using namespace rapport::drivers::synthetic;
    auto sc = parse_scenario(toml, "flpf.toml", ".");
    if (!sc) {
      error = sc.message();
      return;
    }
    Scenario empty = sc.value();
    empty.people.clear();
    SyntheticOptions opt;
    opt.pacing = Pacing::AsFastAsPossible;
    src_ = std::make_unique<SyntheticSource>(sc.value(), opt);
    bg_ = std::make_unique<SyntheticSource>(empty, opt);
    if (Status s = src_->open(); !s) error = s.message();
    if (Status s = bg_->open(); !s) error = s.message();
    if (!error.empty()) return;
    calib = src_->calibration();
    frame.allocate(calib.image_size, true);
    empty_.allocate(calib.image_size, true);
    foreground.create(calib.image_size, CV_8UC1);
    if (Status s = quantiser.init(calib.image_size, perception::HsvBins{}); !s) error = s.message();
  }
  bool render(std::uint64_t index) {
    if (src_->render(index, frame) != hal::GrabStatus::Ok || bg_->render(index, empty_) != hal::GrabStatus::Ok)
      return false;
    for (int y = 0; y < foreground.rows; ++y)
      for (int x = 0; x < foreground.cols; ++x) {
        const float a = frame.truth.depth_m.at<float>(y, x), b = empty_.truth.depth_m.at<float>(y, x);
        foreground.at<std::uint8_t>(y, x) = std::isfinite(a) && !(std::fabs(a - b) <= 0.05f) ? 255 : 0;
      }
    cv::cvtColor(frame.right, gray, cv::COLOR_BGR2GRAY);
    return quantiser.quantise(frame.right);
  }
  perception::FrameInputs inputs(const perception::OcclusionMap* occlusion = nullptr) const {
    return {&quantiser.bins(), &frame.truth.depth_m, &foreground, occlusion, &gray};
  }
  const hal::PersonTruth* person(int id) const {
    for (int i = 0; i < frame.truth.count; ++i)
      if (frame.truth.people[static_cast<std::size_t>(i)].id == id)
        return &frame.truth.people[static_cast<std::size_t>(i)];
    return nullptr;
  }

  std::string error;
  hal::StereoCalibration calib;
  hal::StereoFrame frame;
  cv::Mat foreground, gray;
  perception::HsvQuantiser quantiser;

 private:
  std::unique_ptr<drivers::synthetic::SyntheticSource> src_, bg_;
  hal::StereoFrame empty_;
};

// The box a Viola-Jones detector draws on this person's face: square,
// FaceDetectorConfig::face_width_m wide at the face surface, centred
// BodyModel::detector_box_below_head_m below the head centre. The truth
// face_rect (brow to chin) is not what trackers are fed as detections.
inline cv::Rect detector_box(const hal::PersonTruth& p, const hal::StereoCalibration& calib,
                             const perception::BodyModel& body = {}) {
  const float zf = p.head_m[2] - 0.5f * body.head_depth_m;
  const auto fx = static_cast<float>(calib.fx), fy = static_cast<float>(calib.fy);
  const float cx = static_cast<float>(calib.cx) + fx * p.head_m[0] / zf;
  const float cy = static_cast<float>(calib.cy) + fy * (p.head_m[1] + body.detector_box_below_head_m) / zf;
  const float w = fx * perception::FaceDetectorConfig{}.face_width_m / zf;
  return {static_cast<int>(std::lround(cx - 0.5f * w)), static_cast<int>(std::lround(cy - 0.5f * w)),
          static_cast<int>(std::lround(w)), static_cast<int>(std::lround(w))};
}

}  // namespace rapport::test
