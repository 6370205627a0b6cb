// FaceDetector's state: the pyramid levels and every per-frame buffer, all
// sized by init(). Internal to rapport_faces.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "cascade.hpp"
#include "grouping.hpp"
#include "pyramid.hpp"
#include "rapport/perception/faces/face_detector.hpp"

namespace rapport::perception {

// Depth and foreground are summarised on a grid of kCell x kCell pixel cells:
// the gate then costs one lookup per window, a cell mean is steadier than one
// stereo pixel (and fills small holes), and a level's search region is the
// bounding box of its admissible cells.
inline constexpr int kCell = 4;

struct PyramidLevel {
  float scale = 1.f;  // input pixels per level pixel: > 1 shrinks, < 1 enlarges
  bool upscaled = false;
  cv::Size size;  // level image
  cv::Size rect;  // a window's size in input pixels
  int step = 2;
  float z_near = 0.f, z_far = 0.f;  // depths at which rect.width is a plausible face
  faces::ResizeAxis ax, ay;
  // Per window top-left column / row: the input pixel and the cell of the
  // window centre.
  std::vector<int> centre_px_x, centre_px_y, cell_x, cell_y;
};

struct FaceDetector::Impl {
  FaceDetectorConfig cfg;
  cv::Size image;
  double focal = 0.0;
  double principal_y = 0.0;
  bool ready = false;
  bool far_search = true;  // set_far_search()
  faces::Cascade cascade;
  faces::CompiledCascade compiled;
  std::vector<PyramidLevel> levels;  // window width ascending

  // Per-frame buffers.
  int stride = 0;  // of both integral images
  std::vector<std::uint8_t> level_image;
  int level_step = 0;
  std::vector<std::uint16_t> lines;
  std::vector<std::int32_t> sum;
  std::vector<std::uint32_t> sqsum;
  int cells_w = 0, cells_h = 0;
  std::vector<float> cell_depth;  // mean valid depth, NaN when mostly unknown
  // Admissible level range [lo, hi] of each cell (lo > hi: none).
  std::vector<std::int16_t> cell_level_lo, cell_level_hi;
  // Per level and cell row: first and last admissible cell column (lo > hi:
  // none). A level is searched in bands of such rows, so the resampling and
  // integrals skip rows no face can be centred in (the far-face levels would
  // otherwise resample the whole 2x image for a strip of floor and ceiling).
  std::vector<std::int16_t> row_lo, row_hi;
  std::vector<cv::Rect> raw;
  int nraw = 0;
  int last_level = -1;  // the level search_region last counted in stats.scales
  int first_level = 0;  // where the next frame starts (max_windows) ...
  int first_row = 0;    // ... and the window row in it
  int row_floor = 0;    // rows of the level being searched that this frame skips
  int stopped_row = 0;  // the first row left unsearched when the budget ran out
  faces::RectGrouper grouper;
  std::vector<faces::GroupedRect> grouped;
  std::vector<FaceCandidate> result;
  FaceDetectorStats stats;

  Status setup(const FaceDetectorConfig& config, cv::Size size, double focal_px, double principal_y_px);
  void summarise(const cv::Mat& depth, const cv::Mat& fg, bool gated);
  void search_level(int li, const cv::Mat& gray, const cv::Mat& fg, bool cell_gate);
  void search_region(int li, int xa, int xb, int ya, int yb, const cv::Mat& gray, const cv::Mat& fg, bool cell_gate);
  std::span<const FaceCandidate> finish(bool have_depth);
};

}  // namespace rapport::perception
