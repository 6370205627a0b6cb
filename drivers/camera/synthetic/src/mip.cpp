#include "mip.hpp"

#include <opencv2/imgproc.hpp>

namespace rapport::drivers::synthetic {

MipTexture::MipTexture(const cv::Mat& bgr) {
  CV_Assert(bgr.type() == CV_8UC3 && bgr.cols >= 2 && bgr.rows >= 2);
  levels_[0] = bgr.clone();
  n_ = 1;
  // Halving exactly keeps every level's texels on the level-0 grid; the
  // smallest levels serve faces a few pixels wide, where any average does.
  while (n_ < kMaxLevels) {
    const cv::Mat& prev = levels_[static_cast<std::size_t>(n_ - 1)];
    if (prev.cols % 2 || prev.rows % 2 || prev.cols / 2 < 4 || prev.rows / 2 < 4) break;
    cv::resize(prev, levels_[static_cast<std::size_t>(n_)], cv::Size(prev.cols / 2, prev.rows / 2), 0, 0,
               cv::INTER_AREA);
    ++n_;
  }
}

}  // namespace rapport::drivers::synthetic
