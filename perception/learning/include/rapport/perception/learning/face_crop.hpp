// The face crop the head-pose and smile classifiers read (thesis: grey,
// 48 rows by 40 columns): a face rectangle (brow to chin) resampled by area
// averaging and photometrically normalised. One code path for training
// (rapport-train), evaluation (rapport-eval faces) and the daemon, so the
// classifiers see the same pixels everywhere.
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "rapport/hal/status.hpp"

namespace rapport::perception::learning {

enum class Normalisation {
  None,         // grey levels / 255
  Equalise,     // histogram equalisation, then / 255
  Standardise,  // zero mean over the crop, divided by its sd + 1 grey level
};

const char* to_string(Normalisation n) noexcept;
bool parse_normalisation(std::string_view s, Normalisation& out) noexcept;

struct CropSpec {
  int width = 40, height = 48;
  Normalisation normalisation = Normalisation::Equalise;
  // The crop covers the face rectangle scaled by these about its centre,
  // then moved down by shift_y of the face's height (negative: up).
  float scale_x = 1.0f, scale_y = 1.0f, shift_y = 0.0f;

  int values() const noexcept { return width * height; }
  Status validate() const;
  bool operator==(const CropSpec&) const = default;
};

class FaceCropper {
 public:
  // Allocates for sources up to max_source_width pixels wide.
  Status init(const CropSpec& spec, int max_source_width);
  const CropSpec& spec() const noexcept { return spec_; }

  // Resamples `face` (brow to chin, in gray's pixels, placed by the spec)
  // into out (spec.values() floats, row-major). Pixels beyond the image
  // repeat its border. False when the region is empty or less than
  // min_inside of it lies in the image. No allocation.
  bool crop(const cv::Mat& gray, cv::Rect2f face, std::span<float> out, float min_inside = 0.5f) noexcept;
  // The last crop, 8-bit, before normalisation (for tools that show it).
  const cv::Mat& last_crop() const noexcept { return crop8_; }

 private:
  CropSpec spec_{};
  cv::Mat crop8_, equalised_;
  std::vector<float> row_acc_;
};

}  // namespace rapport::perception::learning
