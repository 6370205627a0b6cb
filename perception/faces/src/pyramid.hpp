// Image pyramid pieces for the cascade: bilinear resampling and integral
// images into caller-owned buffers. Internal to rapport_faces.
//
// Why our own resize: cv::resize allocates per call (AutoBuffer tables and
// line buffers, parallel_for_ state), which the per-frame path may not. This
// one reproduces cv::resize(..., INTER_LINEAR_EXACT) for CV_8UC1 bit for bit
// (OpenCV's fixed-point scheme: 8-bit fractional horizontal taps, 16-bit
// vertical, round half up), which is what CascadeClassifier scales with, and
// can produce any sub-rectangle of the full output without computing the rest
// -- the depth gate resamples only the region a level can have faces in.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace rapport::perception::faces {

// Taps of one axis, built at start-up for a (source size, output size) pair.
struct ResizeAxis {
  int src_size = 0, dst_size = 0;
  // Output i < lo repeats source 0; i >= hi repeats the last source pixel;
  // otherwise c0[i] * src[ofs[i]] + c1[i] * src[ofs[i] + 1], c0 + c1 = 256.
  int lo = 0, hi = 0;
  std::vector<int> ofs;
  std::vector<std::uint16_t> c0, c1;

  void build(int source, int destination);  // allocates
};

// Writes the `roi` part of resize(src -> ax.dst_size x ay.dst_size) to dst
// (roi.width x roi.height, row step dst_step). `lines` is scratch for two rows
// of at least roi.width entries each. src: CV_8UC1 of ax.src_size x ay.src_size.
void resize_roi(const cv::Mat& src, const ResizeAxis& ax, const ResizeAxis& ay, const cv::Rect& roi, std::uint8_t* dst,
                std::size_t dst_step, std::uint16_t* lines) noexcept;

// Sum and squared-sum integral images of a w x h 8-bit image: (h+1) x (w+1)
// entries each, row stride `stride` (>= w + 1). The squared sum wraps modulo
// 2^32 like OpenCV's CV_32S one; window differences stay exact.
void integral(const std::uint8_t* src, std::size_t src_step, int w, int h, std::int32_t* sum, std::uint32_t* sqsum,
              int stride) noexcept;

}  // namespace rapport::perception::faces
