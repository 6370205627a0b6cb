#include "rapport/hal/calibration.hpp"
#include "rapport/hal/opencv_error.hpp"

#include <cmath>
#include <filesystem>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace rapport::hal {

StereoCalibration StereoCalibration::ideal(cv::Size size, double focal_px, double baseline) {
  StereoCalibration c;
  c.image_size = size;
  c.fx = c.fy = focal_px;
  c.cx = (size.width - 1) / 2.0;
  c.cy = (size.height - 1) / 2.0;
  c.baseline_m = baseline;
  return c;
}

Result<StereoCalibration> StereoCalibration::for_camera(const std::string& path, cv::Size frames) {
  if (path.empty()) return ideal(frames, 400.0 * frames.width / 320.0, 0.12);
  auto c = read_yaml(path);
  if (!c) return c;
  const auto text = [](cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); };
  if (c->image_size != frames)
    return Result<StereoCalibration>::error("calibration '" + path + "' is for " + text(c->image_size) +
                                            ", frames are " + text(frames));
  return c;
}

Status StereoCalibration::validate() const {
  if (image_size.width <= 0 || image_size.height <= 0) return Status::error("image size must be positive");
  if (!(fx > 0) || !(fy > 0)) return Status::error("focal lengths fx, fy must be positive");
  if (!(baseline_m > 0)) return Status::error("baseline_m must be positive");
  if (!std::isfinite(cx) || !std::isfinite(cy)) return Status::error("cx, cy must be finite");
  if (has_raw_model()) {
    if (K_left.size() != cv::Size(3, 3) || K_right.size() != cv::Size(3, 3))
      return Status::error("K_left and K_right must be 3x3");
    if (R.size() != cv::Size(3, 3)) return Status::error("R must be 3x3");
    if (T.total() != 3) return Status::error("T must have 3 elements");
  }
  return Status::ok();
}

Status StereoCalibration::rectify(cv::Mat& R1, cv::Mat& R2, cv::Mat& P1, cv::Mat& P2) const {
  if (!has_raw_model()) return Status::error("no raw model to rectify");
  try {
    // Zero disparity at infinity and no invalid pixels (alpha 0): the
    // rectified pair shares fx, fy, cx, cy, so either eye can be the reference.
    cv::Mat Q;
    cv::stereoRectify(K_left, D_left, K_right, D_right, image_size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY,
                      0.0, image_size);
  } catch (const cv::Exception& e) {
    return Status::error("cannot rectify: " + hal::opencv_error(e));
  }
  return Status::ok();
}

Result<StereoCalibration> StereoCalibration::from_raw_model(cv::Size size, const cv::Mat& K_l, const cv::Mat& D_l,
                                                            const cv::Mat& K_r, const cv::Mat& D_r, const cv::Mat& R_lr,
                                                            const cv::Mat& T_lr) {
  StereoCalibration c;
  c.image_size = size;
  K_l.convertTo(c.K_left, CV_64F);
  D_l.convertTo(c.D_left, CV_64F);
  K_r.convertTo(c.K_right, CV_64F);
  D_r.convertTo(c.D_right, CV_64F);
  R_lr.convertTo(c.R, CV_64F);
  T_lr.convertTo(c.T, CV_64F);
  cv::Mat R1, R2, P1, P2;
  if (Status s = c.rectify(R1, R2, P1, P2); !s) return s;
  c.fx = P2.at<double>(0, 0);
  c.fy = P2.at<double>(1, 1);
  c.cx = P2.at<double>(0, 2);
  c.cy = P2.at<double>(1, 2);
  c.baseline_m = std::abs(P2.at<double>(0, 3) / P2.at<double>(0, 0));
  if (Status s = c.validate(); !s) return s;
  return c;
}

Result<RectificationMaps> StereoCalibration::rectification_maps() const {
  if (auto s = validate(); !s) return s;
  RectificationMaps maps;
  if (!has_raw_model()) return maps;  // identity: the pair is already rectified

  cv::Mat R1, R2, P1, P2;
  if (Status s = rectify(R1, R2, P1, P2); !s) return s;
  cv::initUndistortRectifyMap(K_left, D_left, R1, P1, image_size, CV_16SC2, maps.left_x, maps.left_y);
  cv::initUndistortRectifyMap(K_right, D_right, R2, P2, image_size, CV_16SC2, maps.right_x, maps.right_y);
  maps.identity = false;
  return maps;
}

Status StereoCalibration::write_yaml(const std::string& path) const {
  if (auto s = validate(); !s) return s;
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return Status::error("cannot write calibration '" + path + "'");
    fs << "image_width" << image_size.width << "image_height" << image_size.height;
    fs << "fx" << fx << "fy" << fy << "cx" << cx << "cy" << cy << "baseline_m" << baseline_m;
    if (has_raw_model()) {
      fs << "K_left" << K_left << "D_left" << D_left << "K_right" << K_right << "D_right" << D_right << "R" << R << "T"
         << T;
    }
  } catch (const cv::Exception& e) {
    return Status::error("cannot write calibration '" + path + "': " + hal::opencv_error(e));
  }
  return Status::ok();
}

Result<StereoCalibration> StereoCalibration::read_yaml(const std::string& path) {
  if (!std::filesystem::exists(path))
    return Result<StereoCalibration>::error("calibration '" + path + "' does not exist");
  if (std::filesystem::is_directory(path))
    return Result<StereoCalibration>::error("calibration '" + path + "' is a directory, not a file");
  StereoCalibration c;
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) return Result<StereoCalibration>::error("cannot read calibration '" + path + "'");
    const char* required[] = {"image_width", "image_height", "fx", "fy", "cx", "cy", "baseline_m"};
    for (const char* key : required) {
      if (fs[key].empty()) return Result<StereoCalibration>::error(path + ": missing key '" + key + "'");
    }
    c.image_size = {static_cast<int>(fs["image_width"]), static_cast<int>(fs["image_height"])};
    c.fx = fs["fx"];
    c.fy = fs["fy"];
    c.cx = fs["cx"];
    c.cy = fs["cy"];
    c.baseline_m = fs["baseline_m"];
    fs["K_left"] >> c.K_left;
    fs["D_left"] >> c.D_left;
    fs["K_right"] >> c.K_right;
    fs["D_right"] >> c.D_right;
    fs["R"] >> c.R;
    fs["T"] >> c.T;
  } catch (const cv::Exception& e) {
    return Result<StereoCalibration>::error(path + ": " + hal::opencv_error(e));
  }
  if (auto s = c.validate(); !s) return Result<StereoCalibration>::error(path + ": " + s.message());
  return c;
}

}  // namespace rapport::hal
