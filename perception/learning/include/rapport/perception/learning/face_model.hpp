// A trained face classifier as rapport-train writes it and the cues load it:
// one directory with
//   model.yml      task, crop, the files below, and the manifest (data,
//                  command, seed, cross-validated figures, citation);
//   pca.yml        PCA mean and basis (OpenCV FileStorage);
//   class.model    the libsvm classifier, trained with probability estimates;
//   yaw.model, pitch.model   (pose only) libsvm epsilon-SVRs of the angles.
// Thesis: PCA-50 + SVM for the head pose (Sec. 4.1.1), PCA-100 + SVM for
// the smile (Sec. 5.1.1).
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "rapport/hal/status.hpp"
#include "rapport/perception/learning/face_crop.hpp"
#include "rapport/perception/learning/pca.hpp"
#include "rapport/perception/learning/svm.hpp"

namespace rapport::perception::learning {

enum class FaceTask { Pose, Smile };
const char* to_string(FaceTask t) noexcept;
bool parse_face_task(std::string_view s, FaceTask& out) noexcept;

// The classes, in the order probabilities are reported.
// Pose (thesis Sec. 4.1.1): A frontal, B slightly turned, C turned away.
// Smile (Sec. 5.1.1): not smiling, smiling.
inline constexpr int kPoseClasses = 3, kSmileClasses = 2;
int class_count(FaceTask t) noexcept;
const char* class_name(FaceTask t, int c) noexcept;

// Head-pose classes pinned on continuous angles: m = max(|yaw|, |pitch|);
// A below 10 degrees, B below 25, C beyond.
inline constexpr double kPoseBinA_deg = 10.0, kPoseBinB_deg = 25.0;
int pose_class(double yaw_deg, double pitch_deg) noexcept;

struct FaceManifest {
  std::string data, command, citation;
  int seed = 0, folds = 0, samples = 0;
  double c = 0, gamma = 0;                                        // the classifier's grid point
  double yaw_c = 0, yaw_gamma = 0, pitch_c = 0, pitch_gamma = 0;  // the regressions'
  double cv_accuracy = 0;                                         // classification, k-fold
  double cv_yaw_mae_deg = -1, cv_pitch_mae_deg = -1;              // pose, k-fold; -1 not measured
};

struct FaceResult {
  int label = 0;                      // class index, see class_name()
  std::array<double, 3> prob{};       // per class; smile uses [0..1]
  double yaw_deg = 0, pitch_deg = 0;  // pose models with regressors
};

// Reads one file of a model directory by name ("model.yml"), or says why not.
using ModelFileReader = std::function<Result<std::string>(const std::string& name)>;

class FaceModel {
 public:
  static Result<FaceModel> load(const std::string& dir);
  // From any store of the directory's files (the built-in models);
  // `origin` names the directory in messages.
  static Result<FaceModel> load(const ModelFileReader& read, const std::string& origin);
  Status save(const std::string& dir) const;

  FaceTask task() const noexcept { return task_; }
  const CropSpec& crop() const noexcept { return crop_; }
  const FaceManifest& manifest() const noexcept { return manifest_; }
  bool has_angles() const noexcept { return yaw_.has_value() && pitch_.has_value(); }

  // Classifies one crop (crop().values() floats). No allocation.
  void classify(std::span<const float> crop, FaceResult& out) const noexcept;

  // For rapport-train: a model from its parts.
  static Result<FaceModel> assemble(FaceTask task, CropSpec crop, Pca pca, std::string class_model_text,
                                    std::optional<std::string> yaw_text, std::optional<std::string> pitch_text,
                                    FaceManifest manifest);
  const Pca& pca() const noexcept { return pca_; }
  const SvmModel& classifier() const noexcept { return class_; }

 private:
  Status finish();

  FaceTask task_ = FaceTask::Smile;
  CropSpec crop_{};
  FaceManifest manifest_{};
  Pca pca_;
  SvmModel class_;
  std::optional<SvmModel> yaw_, pitch_;
  std::string class_text_, yaw_text_, pitch_text_;  // as written, for save()
  // label -> class index, and scratch.
  std::array<int, kMaxClasses> index_of_label_{};
  mutable std::vector<double> centred_, features_;
};

}  // namespace rapport::perception::learning
