// Where the cues' models come from: a configured directory, or the models
// of config/models compiled into the binary (an empty models_dir), so the
// built-in defaults run from a build tree and from the package alike.
#pragma once

#include <string>

#include "rapport/perception/learning/cnn_face_model.hpp"
#include "rapport/perception/learning/face_model.hpp"

namespace rapport::perception::learning {

// models_dir/name, or the built-in config/models/name when models_dir is "".
Result<FaceModel> load_face_model(const std::string& models_dir, const std::string& name);
// The same for the face-cue network's directory.
Result<CnnFaceModel> load_cnn_face_model(const std::string& models_dir, const std::string& name);
// What load_face_model reads, for messages and --check-config.
std::string face_model_origin(const std::string& models_dir, const std::string& name);

}  // namespace rapport::perception::learning
