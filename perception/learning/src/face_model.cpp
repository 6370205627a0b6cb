#include "rapport/perception/learning/face_model.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>

#include "rapport/hal/opencv_error.hpp"
#include "rapport/hal/text_file.hpp"

namespace rapport::perception::learning {

namespace {

constexpr const char* kModelFile = "model.yml";
constexpr const char* kPcaFile = "pca.yml";
constexpr const char* kClassFile = "class.model";
constexpr const char* kYawFile = "yaw.model";
constexpr const char* kPitchFile = "pitch.model";

Status write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  return out ? Status::ok() : Status::error(path + ": cannot write");
}

}  // namespace

const char* to_string(FaceTask t) noexcept { return t == FaceTask::Pose ? "pose" : "smile"; }

bool parse_face_task(std::string_view s, FaceTask& out) noexcept {
  if (s == "pose") out = FaceTask::Pose;
  else if (s == "smile") out = FaceTask::Smile;
  else return false;
  return true;
}

int class_count(FaceTask t) noexcept { return t == FaceTask::Pose ? kPoseClasses : kSmileClasses; }

const char* class_name(FaceTask t, int c) noexcept {
  static constexpr const char* kPose[] = {"A", "B", "C"};
  static constexpr const char* kSmile[] = {"not_smiling", "smiling"};
  if (c < 0 || c >= class_count(t)) return "?";
  return t == FaceTask::Pose ? kPose[c] : kSmile[c];
}

int pose_class(double yaw_deg, double pitch_deg) noexcept {
  const double m = std::max(std::fabs(yaw_deg), std::fabs(pitch_deg));
  return m < kPoseBinA_deg ? 0 : (m < kPoseBinB_deg ? 1 : 2);
}

Status FaceModel::finish() {
  const int classes = class_count(task_);
  if (pca_.dims() != crop_.values())
    return Status::error("the PCA expects " + std::to_string(pca_.dims()) + " values, the crop gives " +
                         std::to_string(crop_.values()));
  if (!class_.is_classifier()) return Status::error(std::string(kClassFile) + ": not a classifier");
  if (!class_.has_probability())
    return Status::error(std::string(kClassFile) + ": trained without probability estimates (-b 1)");
  if (class_.classes() != classes)
    return Status::error(std::string(kClassFile) + ": " + std::to_string(class_.classes()) + " classes, the " +
                         to_string(task_) + " task has " + std::to_string(classes));
  index_of_label_.fill(-1);
  for (int i = 0; i < classes; ++i) {
    const int label = class_.labels()[static_cast<std::size_t>(i)];
    if (label < 0 || label >= classes)
      return Status::error(std::string(kClassFile) + ": label " + std::to_string(label) + " is not a class index");
    index_of_label_[static_cast<std::size_t>(label)] = i;
  }
  for (const auto* r : {&yaw_, &pitch_})
    if (r->has_value() && (*r)->is_classifier()) return Status::error("the angle models must be regressions");
  centred_.assign(static_cast<std::size_t>(pca_.dims()), 0.0);
  features_.assign(static_cast<std::size_t>(pca_.components()), 0.0);
  return Status::ok();
}

Result<FaceModel> FaceModel::load(const std::string& dir) {
  return load([&dir](const std::string& name) { return hal::read_text_file(dir + "/" + name); }, dir);
}

Result<FaceModel> FaceModel::load(const ModelFileReader& read, const std::string& dir) {
  const std::string yml = dir + "/" + kModelFile;
  FaceModel m;
  std::string task, norm;
  bool angles = false;
  auto yml_text = read(kModelFile);
  if (!yml_text) return Result<FaceModel>::error(yml_text.message() + " (a model directory from rapport-train)");
  try {
    cv::FileStorage fs(yml_text.value(), cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) return Result<FaceModel>::error(yml + ": not an OpenCV FileStorage file");
    fs["task"] >> task;
    if (!parse_face_task(task, m.task_)) return Result<FaceModel>::error(yml + ": task must be pose or smile");
    const cv::FileNode c = fs["crop"];
    m.crop_.width = static_cast<int>(c["width"]);
    m.crop_.height = static_cast<int>(c["height"]);
    // Models before shift_y have one isotropic "scale".
    const float scale = c["scale"].empty() ? 1.f : static_cast<float>(c["scale"]);
    m.crop_.scale_x = c["scale_x"].empty() ? scale : static_cast<float>(c["scale_x"]);
    m.crop_.scale_y = c["scale_y"].empty() ? scale : static_cast<float>(c["scale_y"]);
    m.crop_.shift_y = c["shift_y"].empty() ? 0.f : static_cast<float>(c["shift_y"]);
    c["normalisation"] >> norm;
    if (!parse_normalisation(norm, m.crop_.normalisation))
      return Result<FaceModel>::error(yml + ": crop.normalisation must be none, equalise or standardise");
    angles = static_cast<int>(fs["angles"]) != 0;
    const cv::FileNode f = fs["manifest"];
    f["data"] >> m.manifest_.data;
    f["command"] >> m.manifest_.command;
    f["citation"] >> m.manifest_.citation;
    m.manifest_.seed = static_cast<int>(f["seed"]);
    m.manifest_.folds = static_cast<int>(f["folds"]);
    m.manifest_.samples = static_cast<int>(f["samples"]);
    m.manifest_.c = static_cast<double>(f["C"]);
    m.manifest_.gamma = static_cast<double>(f["gamma"]);
    m.manifest_.cv_accuracy = static_cast<double>(f["cv_accuracy"]);
    m.manifest_.yaw_c = static_cast<double>(f["yaw_C"]);
    m.manifest_.yaw_gamma = static_cast<double>(f["yaw_gamma"]);
    m.manifest_.pitch_c = static_cast<double>(f["pitch_C"]);
    m.manifest_.pitch_gamma = static_cast<double>(f["pitch_gamma"]);
    m.manifest_.cv_yaw_mae_deg = f["cv_yaw_mae_deg"].empty() ? -1 : static_cast<double>(f["cv_yaw_mae_deg"]);
    m.manifest_.cv_pitch_mae_deg = f["cv_pitch_mae_deg"].empty() ? -1 : static_cast<double>(f["cv_pitch_mae_deg"]);
  } catch (const cv::Exception& ex) {
    return Result<FaceModel>::error(yml + ": " + hal::opencv_error(ex));
  }
  if (Status s = m.crop_.validate(); !s) return Result<FaceModel>::error(yml + ": " + s.message());
  auto pca_text = read(kPcaFile);
  if (!pca_text) return pca_text.status();
  auto pca = Pca::parse(pca_text.value(), dir + "/" + kPcaFile);
  if (!pca) return pca.status();
  m.pca_ = std::move(pca.value());
  auto read_svm = [&](const char* name, std::string& text) -> Result<SvmModel> {
    auto t = read(name);
    if (!t) return t.status();
    text = std::move(t.value());
    return SvmModel::parse(text, m.pca_.components(), dir + "/" + name);
  };
  auto cls = read_svm(kClassFile, m.class_text_);
  if (!cls) return cls.status();
  m.class_ = std::move(cls.value());
  if (angles) {
    if (m.task_ != FaceTask::Pose) return Result<FaceModel>::error(yml + ": only a pose model has angles");
    auto yaw = read_svm(kYawFile, m.yaw_text_);
    if (!yaw) return yaw.status();
    auto pitch = read_svm(kPitchFile, m.pitch_text_);
    if (!pitch) return pitch.status();
    m.yaw_ = std::move(yaw.value());
    m.pitch_ = std::move(pitch.value());
  }
  if (Status s = m.finish(); !s) return Result<FaceModel>::error(dir + ": " + s.message());
  return m;
}

Result<FaceModel> FaceModel::assemble(FaceTask task, CropSpec crop, Pca pca, std::string class_model_text,
                                      std::optional<std::string> yaw_text, std::optional<std::string> pitch_text,
                                      FaceManifest manifest) {
  FaceModel m;
  m.task_ = task;
  m.crop_ = crop;
  m.manifest_ = std::move(manifest);
  m.pca_ = std::move(pca);
  const int k = m.pca_.components();
  auto cls = SvmModel::parse(class_model_text, k, kClassFile);
  if (!cls) return cls.status();
  m.class_ = std::move(cls.value());
  m.class_text_ = std::move(class_model_text);
  if (yaw_text.has_value() != pitch_text.has_value()) return Result<FaceModel>::error("yaw and pitch go together");
  if (yaw_text) {
    auto yaw = SvmModel::parse(*yaw_text, k, kYawFile);
    if (!yaw) return yaw.status();
    auto pitch = SvmModel::parse(*pitch_text, k, kPitchFile);
    if (!pitch) return pitch.status();
    m.yaw_ = std::move(yaw.value());
    m.pitch_ = std::move(pitch.value());
    m.yaw_text_ = std::move(*yaw_text);
    m.pitch_text_ = std::move(*pitch_text);
  }
  if (Status s = m.finish(); !s) return s;
  return m;
}

Status FaceModel::save(const std::string& dir) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::error(dir + ": " + ec.message());
  const std::string yml = dir + "/" + kModelFile;
  try {
    cv::FileStorage fs(yml, cv::FileStorage::WRITE);
    if (!fs.isOpened()) return Status::error(yml + ": cannot write");
    fs << "task" << to_string(task_) << "method"
       << "pca_svm";
    fs << "crop"
       << "{"
       << "width" << crop_.width << "height" << crop_.height << "scale_x" << crop_.scale_x << "scale_y" << crop_.scale_y
       << "shift_y" << crop_.shift_y << "normalisation" << to_string(crop_.normalisation) << "}";
    fs << "components" << pca_.components() << "angles" << (has_angles() ? 1 : 0);
    fs << "manifest"
       << "{"
       << "data" << manifest_.data << "command" << manifest_.command << "citation" << manifest_.citation << "seed"
       << manifest_.seed << "folds" << manifest_.folds << "samples" << manifest_.samples << "C" << manifest_.c
       << "gamma" << manifest_.gamma << "cv_accuracy" << manifest_.cv_accuracy;
    if (has_angles())
      fs << "yaw_C" << manifest_.yaw_c << "yaw_gamma" << manifest_.yaw_gamma << "pitch_C" << manifest_.pitch_c
         << "pitch_gamma" << manifest_.pitch_gamma << "cv_yaw_mae_deg" << manifest_.cv_yaw_mae_deg << "cv_pitch_mae_deg"
         << manifest_.cv_pitch_mae_deg;
    fs << "}";
  } catch (const cv::Exception& ex) {
    return Status::error(yml + ": " + hal::opencv_error(ex));
  }
  if (Status s = pca_.save(dir + "/" + kPcaFile); !s) return s;
  if (Status s = write_text(dir + "/" + kClassFile, class_text_); !s) return s;
  if (has_angles()) {
    if (Status s = write_text(dir + "/" + kYawFile, yaw_text_); !s) return s;
    if (Status s = write_text(dir + "/" + kPitchFile, pitch_text_); !s) return s;
  }
  return Status::ok();
}

void FaceModel::classify(std::span<const float> crop, FaceResult& out) const noexcept {
  pca_.project(crop, centred_, features_);
  std::array<double, kMaxClasses> prob{};
  const int label = static_cast<int>(class_.predict_probability(features_, prob));
  out.prob.fill(0.0);
  const int classes = class_count(task_);
  for (int l = 0; l < classes; ++l)
    out.prob[static_cast<std::size_t>(l)] =
        prob[static_cast<std::size_t>(index_of_label_[static_cast<std::size_t>(l)])];
  out.label = label;
  if (has_angles()) {
    out.yaw_deg = yaw_->predict_values(features_, {});
    out.pitch_deg = pitch_->predict_values(features_, {});
  }
}

}  // namespace rapport::perception::learning
