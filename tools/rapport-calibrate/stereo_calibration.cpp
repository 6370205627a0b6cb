#include "stereo_calibration.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>

#include "rapport/hal/opencv_error.hpp"

namespace rapport::calibrate {

Result<CalibrationReport> calibrate(const std::vector<View>& views, const Board& board, cv::Size image,
                                    const Requirements& need) {
  if (Status s = check_views(views, need); !s) return s;
  std::vector<std::vector<cv::Point3f>> object(views.size(), board.object_points());
  std::vector<std::vector<cv::Point2f>> left, right;
  for (const View& v : views) {
    left.push_back(v.left);
    right.push_back(v.right);
  }
  CalibrationReport rep;
  rep.views = static_cast<int>(views.size());
  try {
    // Radial k1, k2 and tangential p1, p2: k3 is for wide lenses and, with a
    // few dozen views, mostly fits noise.
    const int flags = cv::CALIB_FIX_K3;
    const cv::TermCriteria until(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-9);
    cv::Mat K_l, D_l, K_r, D_r, rv, tv;
    rep.rms_left_px = cv::calibrateCamera(object, left, image, K_l, D_l, rv, tv, flags, until);
    rep.rms_right_px = cv::calibrateCamera(object, right, image, K_r, D_r, rv, tv, flags, until);
    cv::Mat R, T, E, F;
    rep.rms_px = cv::stereoCalibrate(object, left, right, K_l, D_l, K_r, D_r, image, R, T, E, F,
                                     flags | cv::CALIB_USE_INTRINSIC_GUESS, until);
    auto c = hal::StereoCalibration::from_raw_model(image, K_l, D_l, K_r, D_r, R, T);
    if (!c) return Result<CalibrationReport>::error(c.message());
    rep.calibration = c.value();
    rep.baseline_m = cv::norm(T);

    cv::Mat R1, R2, P1, P2;
    if (Status s = rep.calibration.rectify(R1, R2, P1, P2); !s) return s;
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < views.size(); ++i) {
      std::vector<cv::Point2f> l, r;
      cv::undistortPoints(left[i], l, rep.calibration.K_left, rep.calibration.D_left, R1, P1);
      cv::undistortPoints(right[i], r, rep.calibration.K_right, rep.calibration.D_right, R2, P2);
      for (std::size_t k = 0; k < l.size(); ++k) {
        const double e = std::abs(static_cast<double>(l[k].y - r[k].y));
        sum += e;
        rep.epipolar_max_px = std::max(rep.epipolar_max_px, e);
        ++n;
      }
    }
    rep.epipolar_mean_px = n > 0 ? sum / static_cast<double>(n) : 0;
  } catch (const cv::Exception& e) {
    return Result<CalibrationReport>::error("calibration failed: " + hal::opencv_error(e));
  }
  return rep;
}

}  // namespace rapport::calibrate
