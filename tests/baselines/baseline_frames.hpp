// A synthetic sequence for the baseline trackers' tests and benchmark: frames
// rendered once at 320x240 and kept (BGR reference image, HSV bin image,
// truth; optionally the truth foreground for the FLPF). No GoogleTest here,
// so the benchmark can use it too.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/hal/stereo_frame.hpp"
#include "rapport/perception/baselines/baseline_tracker.hpp"
#include "rapport/perception/tracking/colour_model.hpp"

namespace rapport::test {

// One person at 2 m walking slowly sideways, left to right at 0.15 m/s
// (~3 px per frame, a face ~36 px wide), facing the camera.
inline const char* kSideways = R"([scenario]
fps = 15.0
duration_s = 8.0
loop = false
seed = 7
[[person]]
id = 1
skin_tone = 2
shirt_color = [60, 90, 170]
path = [[0.0, -0.5, 2.0], [6.67, 0.5, 2.0]]
)";

struct BaselineFrame {
  cv::Mat bgr, bins, depth, foreground;  // foreground/depth only when asked for
  hal::PersonTruth person;               // the scenario's first person
};

struct BaselineSequence {
  std::vector<BaselineFrame> frames;
  hal::StereoCalibration calib;
  std::string error;  // empty on success

  perception::BaselineInputs inputs(std::size_t i) const { return {&frames[i].bgr, &frames[i].bins}; }
};

inline BaselineSequence render_baseline_sequence(const std::string& toml, int frames, bool with_foreground = false,
                                                 const perception::HsvBins& bins = {}) {
  using namespace rapport::drivers::synthetic;
  BaselineSequence seq;
  auto sc = parse_scenario(toml, "baselines.toml", ".");
  if (!sc) {
    seq.error = sc.message();
    return seq;
  }
  Scenario empty_sc = sc.value();
  empty_sc.people.clear();
  SyntheticOptions opt;
  opt.pacing = Pacing::AsFastAsPossible;
  SyntheticSource src(sc.value(), opt), bg(empty_sc, opt);
  if (Status st = src.open(); !st) seq.error = st.message();
  if (Status st = bg.open(); !st) seq.error = st.message();
  perception::HsvQuantiser q;
  if (Status st = q.init(src.calibration().image_size, bins); !st) seq.error = st.message();
  if (!seq.error.empty()) return seq;
  seq.calib = src.calibration();
  hal::StereoFrame f, empty;
  f.allocate(seq.calib.image_size, true);
  empty.allocate(seq.calib.image_size, true);
  for (int i = 0; i < frames; ++i) {
    const auto index = static_cast<std::uint64_t>(i);
    if (src.render(index, f) != hal::GrabStatus::Ok || !q.quantise(f.right) || f.truth.count < 1 ||
        (with_foreground && bg.render(index, empty) != hal::GrabStatus::Ok)) {
      seq.error = "render failed at frame " + std::to_string(i);
      return seq;
    }
    BaselineFrame b;
    b.bgr = f.right.clone();
    b.bins = q.bins().clone();
    b.person = f.truth.people[0];
    if (with_foreground) {
      b.depth = f.truth.depth_m.clone();
      b.foreground.create(seq.calib.image_size, CV_8UC1);
      for (int y = 0; y < b.foreground.rows; ++y)
        for (int x = 0; x < b.foreground.cols; ++x) {
          const float a = f.truth.depth_m.at<float>(y, x), e = empty.truth.depth_m.at<float>(y, x);
          b.foreground.at<std::uint8_t>(y, x) = std::isfinite(a) && !(std::fabs(a - e) <= 0.05f) ? 255 : 0;
        }
    }
    seq.frames.push_back(std::move(b));
  }
  return seq;
}

}  // namespace rapport::test
