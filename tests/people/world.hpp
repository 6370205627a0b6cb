// Synthetic frames and truth foreground for the people tests.
#pragma once

#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/hal/stereo_frame.hpp"

namespace rapport::test {

// Renders frame `index` of a scenario given as TOML, and the same frame with
// the people removed; `foreground` marks pixels whose true depth differs from
// the empty room's by more than 5 cm.
struct WorldFrame {
  hal::StereoFrame frame, empty;
  cv::Mat foreground;  // CV_8UC1 0/255
  hal::StereoCalibration calib;
};

inline WorldFrame render_world(const std::string& toml, std::uint64_t index = 0) {
  using namespace rapport::drivers::synthetic;
  WorldFrame w;
  auto sc = parse_scenario(toml, "test.toml", ".");
  EXPECT_TRUE(sc) << sc.message();
  if (!sc) return w;
  Scenario empty_sc = sc.value();
  empty_sc.people.clear();
  SyntheticOptions opt;
  opt.pacing = Pacing::AsFastAsPossible;
  SyntheticSource src(sc.value(), opt);
  SyntheticSource bg(empty_sc, opt);
  EXPECT_TRUE(src.open());
  EXPECT_TRUE(bg.open());
  w.calib = src.calibration();
  w.frame.allocate(w.calib.image_size, true);
  w.empty.allocate(w.calib.image_size, true);
  EXPECT_EQ(src.render(index, w.frame), hal::GrabStatus::Ok);
  EXPECT_EQ(bg.render(index, w.empty), hal::GrabStatus::Ok);
  w.foreground.create(w.calib.image_size, CV_8UC1);
  for (int y = 0; y < w.foreground.rows; ++y)
    for (int x = 0; x < w.foreground.cols; ++x) {
      const float a = w.frame.truth.depth_m.at<float>(y, x), b = w.empty.truth.depth_m.at<float>(y, x);
      w.foreground.at<std::uint8_t>(y, x) = std::isfinite(a) && !(std::fabs(a - b) <= 0.05f) ? 255 : 0;
    }
  return w;
}

}  // namespace rapport::test
