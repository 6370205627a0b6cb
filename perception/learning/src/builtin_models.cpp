#include "rapport/perception/learning/builtin_models.hpp"

#include "rapport/config/builtin_models.hpp"

namespace rapport::perception::learning {

std::string face_model_origin(const std::string& models_dir, const std::string& name) {
  return models_dir.empty() ? "<built-in>/models/" + name : models_dir + "/" + name;
}

namespace {

template <typename Model>
Result<Model> load_model(const std::string& models_dir, const std::string& name) {
  const std::string origin = face_model_origin(models_dir, name);
  if (!models_dir.empty()) return Model::load(origin);
  return Model::load(
      [&](const std::string& file) -> Result<std::string> {
        const auto text = config::builtin_model_file(name + "/" + file);
        if (!text) return Result<std::string>::error(origin + "/" + file + ": not among the built-in models");
        return std::string(*text);
      },
      origin);
}

}  // namespace

Result<FaceModel> load_face_model(const std::string& models_dir, const std::string& name) {
  return load_model<FaceModel>(models_dir, name);
}

Result<CnnFaceModel> load_cnn_face_model(const std::string& models_dir, const std::string& name) {
  return load_model<CnnFaceModel>(models_dir, name);
}

}  // namespace rapport::perception::learning
