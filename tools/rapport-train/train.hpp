// rapport-train's work, apart from its command line so that tests run it:
// crops, k-fold cross-validation of PCA + SVM over a grid of C and gamma
// (duplicate faces kept in one fold),
// and the final model on every sample, all from one seed.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "face_sets.hpp"
#include "rapport/hal/status.hpp"
#include "rapport/perception/learning/face_model.hpp"

namespace rapport::tools {

struct TrainOptions {
  perception::learning::FaceTask task = perception::learning::FaceTask::Smile;
  perception::learning::CropSpec crop{};
  int components = 0;  // 0: the thesis' (pose 50, smile 100)
  bool whiten = true;
  bool angles = true;  // pose: also the yaw and pitch regressions
  int folds = 5;
  unsigned seed = 1;
  // Grid: C values, and gamma as multiples of 1/components; every pair is
  // tried for the classifier and for the regressions.
  std::vector<double> c{1, 4, 16};
  std::vector<double> gamma_scale{0.5, 1, 2};
  // Or explicit (C, gamma multiple) points, the classifier's and the
  // regressions' apart (what a manifest records): a non-empty list replaces
  // the grid for its models.
  std::vector<std::pair<double, double>> class_points, angle_points;
  double svr_epsilon_deg = 1.0;
  std::string data, command;                         // for the manifest
  std::function<void(const std::string&)> progress;  // may be empty
};

struct GridPoint {
  double c = 0, gamma = 0;
  double accuracy = -1;                 // classification, cross-validated; -1 not tried
  double yaw_mae = -1, pitch_mae = -1;  // pose regressions, cross-validated; -1 not tried
};

// For the CNN trainer (tools/rapport-train/cnn): every face of `samples`
// cropped as the daemon crops it (`crop`, before normalisation), the same
// centre with `context` times the region around it at the same resolution
// (room for augmentation), and per face smile, yaw, pitch and duplicate
// group, as NumPy files crops.npy, context.npy and labels.npy in `dir`.
Status export_crops(const std::vector<FaceSample>& samples, const perception::learning::CropSpec& crop, float context,
                    const std::string& dir);

struct TrainReport {
  int duplicates = 0;  // faces that repeat another (kept in its fold)
  std::vector<GridPoint> grid;
  GridPoint best_class, best_yaw, best_pitch;
};

// Groups of the same face, as each sample's group's representative (a
// member's index; the representative's is its own): GENKI-4K holds identical and near-identical images (some with
// different pose labels), and a face in both a training and a test fold
// would flatter the cross-validation. Near-identical: the 16x16
// area-averaged images correlate above 0.985.
std::vector<int> duplicate_groups(const std::vector<FaceSample>& samples);

// Trains on `samples` (each with a face and the task's labels) and returns
// the model and what the cross-validation measured.
Result<perception::learning::FaceModel> train_face_model(const std::vector<FaceSample>& samples,
                                                         const TrainOptions& opt, TrainReport& report);

}  // namespace rapport::tools
