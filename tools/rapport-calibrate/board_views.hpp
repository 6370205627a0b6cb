// The chessboard views rapport-calibrate collects: the board found in both
// eyes (cv::findChessboardCorners, cv::cornerSubPix), kept when it shows
// the board somewhere new, and the coverage of the views so far. Where and
// how the board is seen is measured as ROS' camera_calibration does: the
// centre (x, y), the size and the skew of the outer corners' quadrilateral.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/hal/status.hpp"

namespace rapport::calibrate {

struct Board {
  cv::Size inner{9, 6};  // inner corners per row, per column
  double square_m = 0.035;
  // The board's corners in its own plane (z = 0), metres, row by row as
  // cv::findChessboardCorners orders them.
  std::vector<cv::Point3f> object_points() const;
};

// Each in [0, 1]: the centre across and down the image, the square root of
// the quadrilateral's area over the image's, and how far its top-left angle
// is from square (min(1, 2 |pi/2 - angle|)).
struct ViewShape {
  double x = 0, y = 0, size = 0, skew = 0;
};

struct View {
  std::vector<cv::Point2f> left, right;  // the inner corners in each eye
  ViewShape shape;                       // in the reference (right) eye
  std::uint64_t sequence = 0;
};

// The spread of the views: max - min of each shape measure.
struct Coverage {
  double x = 0, y = 0, size = 0, skew = 0;
};

// What a calibration needs before it is tried. The default ranges are about
// half of camera_calibration's ideal ones (0.7, 0.7, 0.4, 0.5): the views must
// reach across the image, nearer and farther, and tilted, or the focal length
// and the baseline are not pinned down.
struct Requirements {
  int min_views = 15;
  Coverage min_range{0.3, 0.3, 0.15, 0.25};
};

class ViewCollector {
 public:
  enum class Outcome { NoBoard, OneEye, Similar, Added };

  // `min_distance`: a view is kept when its shape differs from every kept
  // one by at least this much (the sum of the four differences).
  ViewCollector(Board board, cv::Size image, double min_distance = 0.2);

  // Looks for the board in both images of a pair (BGR or grey).
  Outcome offer(const cv::Mat& left, const cv::Mat& right, std::uint64_t sequence);

  const std::vector<View>& views() const noexcept { return views_; }
  // How often offer() came to each outcome.
  int count(Outcome o) const noexcept { return counts_[static_cast<int>(o)]; }
  Coverage coverage() const noexcept;
  const Board& board() const noexcept { return board_; }
  cv::Size image_size() const noexcept { return image_; }

 private:
  Outcome judge(const cv::Mat& left, const cv::Mat& right, std::uint64_t sequence);
  bool find(const cv::Mat& image, std::vector<cv::Point2f>& corners);

  Board board_;
  cv::Size image_;
  double min_distance_;
  cv::Mat grey_;
  std::vector<View> views_;
  int counts_[4] = {};
};

ViewShape shape_of(const std::vector<cv::Point2f>& corners, cv::Size inner, cv::Size image);

// Ok, or why these views cannot make a calibration and what to do about it.
Status check_views(const std::vector<View>& views, const Requirements& need);

// "views 12  x [#####-----] y [...] size [...] skew [...]": progress towards
// the requirements, for a terminal.
std::string progress_line(const ViewCollector& c, const Requirements& need);

}  // namespace rapport::calibrate
