// A frame of the synthetic world's default scenario at a chosen width (the
// focal length scales with it), for the stereo tests and benchmark.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"

namespace rapport::test {

struct SyntheticPair {
  hal::StereoFrame frame;  // BGR pair, truth depth in right-image pixels
  hal::StereoCalibration calib;
};

// Empty message on success.
inline std::string render_default_pair(int width, SyntheticPair& out, std::uint64_t index = 0) {
  auto scenario = drivers::synthetic::default_scenario();
  if (!scenario) return scenario.message();
  drivers::synthetic::Scenario sc = std::move(scenario.value());
  sc.camera.width = width;
  sc.camera.height = width * 3 / 4;
  drivers::synthetic::SyntheticSource src(std::move(sc), {drivers::synthetic::Pacing::AsFastAsPossible, {}, 0});
  if (auto s = src.open(); !s) return s.message();
  out.frame.allocate(src.frame_size(), true);
  if (src.render(index, out.frame) != hal::GrabStatus::Ok) return "render failed: " + src.last_error();
  out.calib = src.calibration();
  return {};
}

}  // namespace rapport::test
