// The labelled face sets rapport-train learns from and rapport-eval faces
// scores on, in their published layouts:
//   genki   DIR/labels.csv (file,smile,yaw_rad,pitch_rad,roll_rad) and
//           DIR/images/FILE: 64x64 face crops (MPLab GENKI-4K);
//   cmu     DIR/<subject>/<user>_<pose>_<expression>_<eyes>[_2|_4].pgm:
//           head-and-shoulders images (CMU Face Images, T. Mitchell), each
//           picture once, at the largest size on disk, scaled to 128x120;
//   smiles  DIR/positives/**/*.jpg and DIR/negatives/**/*.jpg: 64x64 grey
//           face crops, smiling and not.
#pragma once

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "rapport/hal/status.hpp"

namespace rapport::tools {

enum class FaceSetKind { Genki, Cmu, Smiles };
bool parse_face_set(std::string_view s, FaceSetKind& out) noexcept;

struct FaceSample {
  std::string path;
  cv::Mat gray;  // the whole image, CV_8UC1
  // Where the face (brow to chin) is, when the layout says: the crop sets'
  // images are faces. Empty (width 0) when it must be placed.
  cv::Rect2f face{};
  int smile = -1;                         // 1 smiling, 0 not, -1 unknown
  double yaw_deg = NAN, pitch_deg = NAN;  // + yaw = the person's left, + pitch = up
  int frontal = -1;                       // 1 frontal, 0 turned, -1 unknown
  std::string subject;                    // who, where the layout says (cross-validation groups)
};

struct FaceSetOptions {
  // The brow-to-chin face inside a crop set's square image, as fractions of
  // its side: x, y, width, height. GENKI's crops run from the brow or
  // forehead to the chin and span the cheeks: the full height and the
  // central width at the crop's 40:48 aspect.
  cv::Rect2f crop_face{1.f / 12.f, 0.f, 10.f / 12.f, 1.f};
};

// Reads every image of a set (decoded, grey). An unreadable image or a bad
// label line is an error naming the file, never a silent skip.
Result<std::vector<FaceSample>> read_face_set(FaceSetKind kind, const std::string& dir, const FaceSetOptions& opt);

}  // namespace rapport::tools
