// The face-cue network as a model directory (tools/rapport-train/cnn writes
// it): one pass gives the smile, the head-pose class and yaw and pitch.
//   model.yml      task face, method cnn, the crop, the output layout and
//                  the manifest (data, command, seed, cross-validated figures)
//   cnn.yml        the layers (Cnn)
//   reference.yml  inputs and the trainer's outputs, for the parity test
#pragma once

#include <map>
#include <string>
#include <vector>

#include "rapport/perception/learning/cnn.hpp"
#include "rapport/perception/learning/face_crop.hpp"
#include "rapport/perception/learning/face_model.hpp"

namespace rapport::perception::learning {

// What the face cues publish of one face, by either method.
struct FaceEstimate {
  FaceResult pose;       // label A/B/C, its probabilities, yaw and pitch
  double smile = 0.0;    // P(smiling)
  bool smiling = false;  // the smile classifier's decision
};

class CnnFaceModel {
 public:
  static Result<CnnFaceModel> load(const ModelFileReader& read, const std::string& origin);
  static Result<CnnFaceModel> load(const std::string& dir);

  const CropSpec& crop() const noexcept { return crop_; }
  const Cnn& net() const noexcept { return net_; }
  // The manifest's numbers by key ("cv_smile_accuracy", "seed", ...).
  const std::map<std::string, double>& manifest() const noexcept { return manifest_; }
  const std::string& command() const noexcept { return command_; }

  // One crop (crop().values() floats, normalised as crop() says). No allocation.
  void classify(std::span<const float> crop, FaceEstimate& out) const noexcept;

 private:
  CropSpec crop_{};
  Cnn net_;
  double angle_scale_ = 1.0;
  std::map<std::string, double> manifest_;
  std::string command_;
  mutable std::vector<float> out_;
};

}  // namespace rapport::perception::learning
