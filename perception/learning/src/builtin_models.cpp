#include "rapport/perception/learning/builtin_models.hpp"

#include "rapport/config/builtin_models.hpp"

namespace rapport::perception::learning {

std::string face_model_origin(const std::string& models_dir, const std::string& name) {
  return models_dir.empty() ? "<built-in>/models/" + name : models_dir + "/" + name;
}

Result<FaceModel> load_face_model(const std::string& models_dir, const std::string& name) {
  const std::string origin = face_model_origin(models_dir, name);
  if (!models_dir.empty()) return FaceModel::load(origin);
  return FaceModel::load(
      [&](const std::string& file) -> Result<std::string> {
        const auto text = config::builtin_model_file(name + "/" + file);
        if (!text) return Result<std::string>::error(origin + "/" + file + ": not among the built-in models");
        return std::string(*text);
      },
      origin);
}

}  // namespace rapport::perception::learning

namespace rapport::perception::learning {

Status FaceClassifier::init(const std::string& models_dir, const std::string& name, FaceTask task, int image_width) {
  auto m = load_face_model(models_dir, name);
  if (!m) return m.status();
  if (m.value().task() != task) return Status::error(name + ": not a " + to_string(task) + " model");
  model_.emplace(std::move(m.value()));
  if (Status s = cropper_.init(model_->crop(), image_width); !s) return s;
  crop_.assign(static_cast<std::size_t>(model_->crop().values()), 0.f);
  FaceResult warm;
  model_->classify(crop_, warm);
  return Status::ok();
}

bool FaceClassifier::classify(const cv::Mat& gray, cv::Rect2f face, FaceResult& out) noexcept {
  if (!cropper_.crop(gray, face, crop_)) return false;
  model_->classify(crop_, out);
  return true;
}

}  // namespace rapport::perception::learning
