// Stereo calibration from the collected chessboard views, the way users of
// OpenCV expect: cv::calibrateCamera per eye for a start, cv::stereoCalibrate
// for both and their pose, cv::stereoRectify (through
// hal::StereoCalibration, as the daemon rectifies) for the rectified pair.
#pragma once

#include <vector>

#include "board_views.hpp"
#include "rapport/hal/calibration.hpp"
#include "rapport/hal/status.hpp"

namespace rapport::calibrate {

struct CalibrationReport {
  hal::StereoCalibration calibration;  // raw model included; write_yaml() makes calibration.yml
  int views = 0;
  double rms_px = 0;                         // cv::stereoCalibrate's RMS reprojection error, both eyes
  double rms_left_px = 0, rms_right_px = 0;  // each eye's own calibration
  // After rectification, |y_left - y_right| of the same corner.
  double epipolar_mean_px = 0, epipolar_max_px = 0;
  double baseline_m = 0;  // |T|
};

// Refuses (check_views) before it tries.
Result<CalibrationReport> calibrate(const std::vector<View>& views, const Board& board, cv::Size image,
                                    const Requirements& need = {});

}  // namespace rapport::calibrate
