// The thesis' stereo core (ch. 2.2): SAD correlation over an x-Sobel
// prefiltered pair, as the Bumblebee's Triclops library and cv::StereoBM do,
// with every buffer sized in init() so that compute() never allocates.
//
// The window sums are incremental (column sums carried down the image, a
// window slid along the row), so a frame costs O(W*H*D) whatever the block
// size. All disparities of one pixel lie contiguously as int16, and the inner
// loops run over fixed blocks of 16 disparities, which GCC vectorises at -O2.
//
// Where it departs from cv::StereoBM: the left-right check compares with the
// best match of the target pixel over ALL reference pixels (the cost volume's
// other diagonal, kept as a running minimum), not only over the winners; a
// winner at either end of the disparity range is rejected; speckle_range is
// in pixels (StereoBM reads 1/16 px); and the band at the image's edge where
// the target holds only part of the range (StereoBM leaves it unmatched,
// num_disparities wide) is matched over the disparities it holds.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/perception/stereo/stereo.hpp"
#include "speckle_filter.hpp"

namespace rapport::perception::detail {

class SadMatcher {
 public:
  // Checks this matcher's limits (int16 window sums, an image wider than the
  // disparity range plus the block) and allocates every buffer.
  Status init(const StereoConfig& config, cv::Size size, Reference reference);

  // left, right: rectified CV_8UC1 of the init() size. disp16: continuous
  // CV_16SC1 of that size, written as cv::StereoBM writes its output: the
  // reference image's disparity x16, (min_disparity - 1) * 16 where unmatched.
  void compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disp16) noexcept;

 private:
  using Cost = std::int16_t;

  void match_row(int y, std::int16_t* out) noexcept;

  StereoConfig config_;
  bool mirrored_ = false;  // Reference::Left: matched as the mirror image
  int width_ = 0, height_ = 0;
  int radius_ = 0, ndisp_ = 0;
  int x_first_ = 0, x_count_ = 0;  // reference columns with a full window and at least 3 disparities
  int x_full_ = 0;                 // the first x_full_ of them have the whole range
  int col_count_ = 0;              // columns the window sums span
  std::int16_t invalid_ = 0;

  cv::Mat mirror_ref_, mirror_tgt_;              // mirrored inputs (Reference::Left)
  std::vector<std::uint8_t> pre_ref_, pre_tgt_;  // prefiltered, width_ x height_
  std::vector<std::uint8_t> neutral_row_;        // adds nothing to any sum
  std::vector<Cost> col_sums_;                   // col_count_ x ndisp_
  std::vector<Cost> zero_col_;                   // leaves the first window of a row
  std::vector<Cost> window_;                     // ndisp_: sums of the current window
  std::vector<int> tex_cols_;                    // texture column sums
  std::vector<Cost> target_min_, target_key_;    // per target pixel, for left-right check
  std::vector<Cost> iota_, down_;                // d, and ndisp_ - d: argmin keys
  std::vector<std::int16_t> row_disp16_, row_arg_;
  SpeckleFilter speckle_;
};

}  // namespace rapport::perception::detail
