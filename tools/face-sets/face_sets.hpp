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
#include <limits>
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
  int smile = -1;  // 1 smiling, 0 not, -1 unknown
  double yaw_deg = std::numeric_limits<double>::quiet_NaN(),
         pitch_deg = std::numeric_limits<double>::quiet_NaN();  // + yaw = the person's left, + pitch = up
  int frontal = -1;                                             // 1 frontal, 0 turned, -1 unknown
  std::string subject;                                          // who, where the layout says (cross-validation groups)
};

struct FaceSetOptions {
  // The brow-to-chin face inside a crop set's square image, as fractions of
  // its side: x, y, width, height. GENKI's crops are the frontal Haar
  // cascade's box widened by 2.4% (measured on the set); the body model puts
  // the brow-to-chin face (0.17 x 0.21 m) 0.017 m below that box's centre
  // (0.196 m wide), so in the crop it spans 0.847 x 1.046 of the side, its
  // centre 0.085 of the side below the crop's.
  cv::Rect2f crop_face{0.0765f, 0.0617f, 0.847f, 1.046f};
};

// Reads every image of a set (decoded, grey). An unreadable image or a bad
// label line is an error naming the file, never a silent skip.
Result<std::vector<FaceSample>> read_face_set(FaceSetKind kind, const std::string& dir, const FaceSetOptions& opt);

}  // namespace rapport::tools
