// Head pose and smile of one face, by the method [cues] face_method names:
//   pca_svm  the thesis' method (Sec. 4.1.1, 5.1.1): PCA + SVM, two models
//            (config/models/pose, config/models/smile), one crop when their
//            crop specs agree;
//   cnn      the face-cue network (config/models/face-cnn): one crop and
//            one forward pass give the smile, the pose class, yaw and pitch.
// The cues, rapport-eval and the benchmarks all estimate through this, so
// they see the same crops and the same decisions.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "rapport/perception/learning/cnn_face_model.hpp"
#include "rapport/perception/learning/face_crop.hpp"
#include "rapport/perception/learning/face_model.hpp"

namespace rapport::perception::learning {

enum class FaceMethod { PcaSvm, Cnn };

const char* to_string(FaceMethod m) noexcept;
bool parse_face_method(std::string_view s, FaceMethod& out) noexcept;
// The model directories a method reads, under models_dir.
std::vector<std::string> face_method_models(FaceMethod m);

class FaceEstimator {
 public:
  // Loads the method's models from models_dir ("" the built-in ones),
  // allocates for images up to image_width and estimates once, so the
  // first person is not slowed by page faults in the model.
  Status init(const std::string& models_dir, FaceMethod method, int image_width);
  // For tools whose images grow: reallocates the crop rows only.
  Status widen(int image_width);

  // Crops `face` (brow to chin) from gray and estimates; false when the face
  // cannot be cropped. No allocation.
  bool estimate(const cv::Mat& gray, cv::Rect2f face, FaceEstimate& out) noexcept;

  FaceMethod method() const noexcept { return method_; }
  bool has_angles() const noexcept;
  // The last crop, 8-bit, before normalisation (the pose crop for pca_svm).
  const cv::Mat& last_crop() const noexcept { return first_.last_crop(); }

 private:
  FaceMethod method_ = FaceMethod::Cnn;
  std::optional<CnnFaceModel> cnn_;
  std::optional<FaceModel> pose_, smile_;
  // first_ crops for the network or the pose model; second_ for the smile
  // model when its crop differs from the pose model's.
  FaceCropper first_, second_;
  bool second_crop_ = false;
  std::vector<float> first_buf_, second_buf_;
};

}  // namespace rapport::perception::learning
