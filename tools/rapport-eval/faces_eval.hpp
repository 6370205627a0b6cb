// rapport-eval faces: the head-pose and smile classifiers scored on labelled
// face sets (the face-set layouts of tools/face-sets).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "face_sets.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/perception/learning/face_estimator.hpp"

namespace rapport::eval {

struct FacesOptions {
  perception::learning::FaceTask task = perception::learning::FaceTask::Smile;
  tools::FaceSetKind set = tools::FaceSetKind::Genki;
  std::vector<std::string> dirs;
  std::string models_dir;  // "" the built-in models
  perception::learning::FaceMethod method = perception::learning::FaceMethod::Cnn;
  std::string dump_dir;  // when set, every crop is written there as a PNG
};

struct FacesScore {
  int classes = 2;
  int n = 0, unplaced = 0;
  // confusion[truth][predicted]; the last column counts the unplaced faces.
  std::array<std::array<int, 4>, 3> confusion{};
  double yaw_abs_sum = 0, pitch_abs_sum = 0;
  int angle_n = 0;
  int frontal_n = 0, frontal_right = 0;  // frontal (class A) vs not, where labelled
  std::string model_note;                // e.g. that the model was trained on this set

  double accuracy() const noexcept;
  nlohmann::ordered_json to_json() const;
};

Result<FacesScore> evaluate_faces(const FacesOptions& opt);
void print_faces(const FacesOptions& opt, const FacesScore& s);

}  // namespace rapport::eval
