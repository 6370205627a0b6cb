// Stereo calibration: intrinsics, extrinsics and rectification maps.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "rapport/hal/status.hpp"

namespace rapport::hal {

// Maps produced once at start, used per frame with cv::remap.
struct RectificationMaps {
  cv::Mat left_x, left_y, right_x, right_y;  // CV_16SC2 / CV_16UC1 fixed point
  bool identity = true;                      // already-rectified source: skip remap
};

// Calibration of a stereo pair. fx, fy, cx, cy and baseline describe the
// rectified pair (what disparity and depth use). The raw per-camera matrices
// are optional: when empty the pair is taken as already rectified.
struct StereoCalibration {
  cv::Size image_size{320, 240};
  double fx = 400.0, fy = 400.0, cx = 159.5, cy = 119.5;
  double baseline_m = 0.12;

  // Raw camera model (optional). R, T: pose of the right camera w.r.t. the left.
  cv::Mat K_left, D_left, K_right, D_right, R, T;

  // An ideal, already-rectified pair (synthetic world).
  static StereoCalibration ideal(cv::Size size, double focal_px, double baseline_m);
  // A pair that is not rectified yet, from its raw model (cv::stereoCalibrate's
  // K, D, R, T; the left camera is the first): fx .. baseline_m are those of
  // the rectified pair that rectification_maps() produces.
  static Result<StereoCalibration> from_raw_model(cv::Size size, const cv::Mat& K_left, const cv::Mat& D_left,
                                                  const cv::Mat& K_right, const cv::Mat& D_right, const cv::Mat& R,
                                                  const cv::Mat& T);

  // What a camera source opens with: `path` read and checked to be for
  // frames of `frames`, or for an empty path an ideal pair (bring-up only:
  // 400 px of focal length per 320 px of width, a 120 mm baseline).
  static Result<StereoCalibration> for_camera(const std::string& path, cv::Size frames);

  bool has_raw_model() const noexcept { return !K_left.empty() && !K_right.empty(); }
  Status validate() const;

  // Z = f*b/d. Callers mark d <= 0 as invalid before calling.
  double depth_from_disparity(double disparity_px) const noexcept { return fx * baseline_m / disparity_px; }
  double disparity_from_depth(double depth_m) const noexcept { return fx * baseline_m / depth_m; }

  Result<RectificationMaps> rectification_maps() const;
  // cv::stereoRectify of the raw model as rectification_maps() uses it:
  // rotations R1, R2 and projections P1, P2 of the left and right camera.
  Status rectify(cv::Mat& R1, cv::Mat& R2, cv::Mat& P1, cv::Mat& P2) const;

  // OpenCV FileStorage YAML (keys: image_width, image_height, fx, fy, cx, cy,
  // baseline_m, and optionally K_left, D_left, K_right, D_right, R, T).
  Status write_yaml(const std::string& path) const;
  static Result<StereoCalibration> read_yaml(const std::string& path);
};

// One standard error of stereo depth per m^2 of depth: the error grows as
// dZ = Z^2 / (f b) * dd, and this is a 0.5 px disparity error at the
// Bumblebee's f b = 48 px m. Every depth tolerance and margin is built on it.
inline constexpr float kStereoErrorPerM2 = 0.01f;
constexpr float stereo_error_m(float z_m) noexcept { return kStereoErrorPerM2 * z_m * z_m; }

}  // namespace rapport::hal
