// What an OpenCV exception says, for a user-facing message: its description
// and the function that raised it, without OpenCV's version, source file and
// line ("Input file is invalid (in open)", not "OpenCV(4.6.0)
// ./modules/core/src/persistence.cpp:692: error: (-5:Bad argument) ...").
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace rapport::hal {

inline std::string opencv_error(const cv::Exception& e) {
  std::string s = e.err.empty() ? "OpenCV error " + std::to_string(e.code) : e.err;
  if (!e.func.empty()) s += " (in " + e.func + ")";
  return s;
}

}  // namespace rapport::hal
