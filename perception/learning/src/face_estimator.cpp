#include "rapport/perception/learning/face_estimator.hpp"

#include "rapport/perception/learning/builtin_models.hpp"

namespace rapport::perception::learning {

namespace {
constexpr int kSmiling = 1;  // the smile model's class index, see class_name()
}

const char* to_string(FaceMethod m) noexcept { return m == FaceMethod::Cnn ? "cnn" : "pca_svm"; }

bool parse_face_method(std::string_view s, FaceMethod& out) noexcept {
  if (s == "cnn") out = FaceMethod::Cnn;
  else if (s == "pca_svm") out = FaceMethod::PcaSvm;
  else return false;
  return true;
}

std::vector<std::string> face_method_models(FaceMethod m) {
  if (m == FaceMethod::Cnn) return {"face-cnn"};
  return {"pose", "smile"};
}

Status FaceEstimator::init(const std::string& models_dir, FaceMethod method, int image_width) {
  method_ = method;
  cnn_.reset();
  pose_.reset();
  smile_.reset();
  if (method == FaceMethod::Cnn) {
    auto m = load_cnn_face_model(models_dir, "face-cnn");
    if (!m) return m.status();
    cnn_.emplace(std::move(m.value()));
  } else {
    for (auto [task, slot] : {std::pair{FaceTask::Pose, &pose_}, std::pair{FaceTask::Smile, &smile_}}) {
      const char* name = to_string(task);
      auto m = load_face_model(models_dir, name);
      if (!m) return m.status();
      if (m.value().task() != task)
        return Status::error(face_model_origin(models_dir, name) + ": not a " + name + " model");
      slot->emplace(std::move(m.value()));
    }
  }
  if (Status s = widen(image_width); !s) return s;
  FaceEstimate warm;
  if (cnn_) {
    cnn_->classify(first_buf_, warm);
  } else {
    pose_->classify(first_buf_, warm.pose);
    smile_->classify(second_crop_ ? second_buf_ : first_buf_, warm.pose);
  }
  return Status::ok();
}

Status FaceEstimator::widen(int image_width) {
  const CropSpec& first = cnn_ ? cnn_->crop() : pose_->crop();
  if (Status s = first_.init(first, image_width); !s) return s;
  first_buf_.assign(static_cast<std::size_t>(first.values()), 0.f);
  second_crop_ = smile_ && !(smile_->crop() == first);
  if (second_crop_) {
    if (Status s = second_.init(smile_->crop(), image_width); !s) return s;
    second_buf_.assign(static_cast<std::size_t>(smile_->crop().values()), 0.f);
  }
  return Status::ok();
}

bool FaceEstimator::has_angles() const noexcept { return cnn_ || (pose_ && pose_->has_angles()); }

bool FaceEstimator::estimate(const cv::Mat& gray, cv::Rect2f face, FaceEstimate& out) noexcept {
  if (!first_.crop(gray, face, first_buf_)) return false;
  if (cnn_) {
    cnn_->classify(first_buf_, out);
    return true;
  }
  if (second_crop_ && !second_.crop(gray, face, second_buf_)) return false;
  pose_->classify(first_buf_, out.pose);
  FaceResult smile;
  smile_->classify(second_crop_ ? second_buf_ : first_buf_, smile);
  out.smile = smile.prob[kSmiling];
  out.smiling = smile.label == kSmiling;
  return true;
}

}  // namespace rapport::perception::learning
