// Where the cues' models come from: a configured directory, or the models
// of config/models compiled into the binary (an empty models_dir), so the
// built-in defaults run from a build tree and from the package alike.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rapport/perception/learning/face_model.hpp"

namespace rapport::perception::learning {

// models_dir/name, or the built-in config/models/name when models_dir is "".
Result<FaceModel> load_face_model(const std::string& models_dir, const std::string& name);
// What load_face_model reads, for messages and --check-config.
std::string face_model_origin(const std::string& models_dir, const std::string& name);

}  // namespace rapport::perception::learning

namespace rapport::perception::learning {

// What a face cue holds: its model, a cropper for it, and the crop buffer.
// init() loads models_dir/name (built-in when ""), checks its task,
// allocates for images up to `image_width` and classifies once, so that the
// first person's run is not slowed by page faults in the support vectors.
class FaceClassifier {
 public:
  Status init(const std::string& models_dir, const std::string& name, FaceTask task, int image_width);
  // Crops `face` (brow to chin) from gray and classifies it; false when the
  // face cannot be cropped. No allocation.
  bool classify(const cv::Mat& gray, cv::Rect2f face, FaceResult& out) noexcept;

 private:
  std::optional<FaceModel> model_;
  FaceCropper cropper_;
  std::vector<float> crop_;
};

}  // namespace rapport::perception::learning
