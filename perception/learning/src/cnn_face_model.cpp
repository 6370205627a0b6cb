#include "rapport/perception/learning/cnn_face_model.hpp"

#include <cmath>

#include <opencv2/core.hpp>

#include "rapport/hal/opencv_error.hpp"
#include "rapport/hal/text_file.hpp"

namespace rapport::perception::learning {

namespace {

// The output vector's layout, as the trainer (facenet.py OUTPUTS) writes it.
constexpr const char* kOutputs = "smile_not smile_yes yaw pitch pose_a pose_b pose_c";
constexpr int kOutputCount = 7;

}  // namespace

Result<CnnFaceModel> CnnFaceModel::load(const std::string& dir) {
  return load([&dir](const std::string& name) { return hal::read_text_file(dir + "/" + name); }, dir);
}

Result<CnnFaceModel> CnnFaceModel::load(const ModelFileReader& read, const std::string& origin) {
  const std::string& dir = origin;
  using R = Result<CnnFaceModel>;
  const std::string yml = dir + "/model.yml";
  auto text = read("model.yml");
  if (!text) return R::error(text.message() + " (a model directory from tools/rapport-train/cnn)");
  CnnFaceModel m;
  try {
    cv::FileStorage fs(text.value(), cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) return R::error(yml + ": not an OpenCV FileStorage file");
    std::string task, method, outputs, norm;
    fs["task"] >> task;
    fs["method"] >> method;
    fs["outputs"] >> outputs;
    if (task != "face" || method != "cnn") return R::error(yml + ": not a face CNN (task face, method cnn)");
    if (outputs != kOutputs) return R::error(yml + ": outputs must be '" + std::string(kOutputs) + "'");
    const cv::FileNode c = fs["crop"];
    m.crop_.width = static_cast<int>(c["width"]);
    m.crop_.height = static_cast<int>(c["height"]);
    m.crop_.scale_x = static_cast<float>(c["scale_x"]);
    m.crop_.scale_y = static_cast<float>(c["scale_y"]);
    m.crop_.shift_y = static_cast<float>(c["shift_y"]);
    c["normalisation"] >> norm;
    if (!parse_normalisation(norm, m.crop_.normalisation))
      return R::error(yml + ": crop.normalisation must be none, equalise or standardise");
    m.angle_scale_ = static_cast<double>(fs["angle_scale"]);
    const cv::FileNode man = fs["manifest"];
    for (const cv::FileNode& f : man) {
      if (f.isReal() || f.isInt()) m.manifest_[f.name()] = static_cast<double>(f);
    }
    man["command"] >> m.command_;
  } catch (const cv::Exception& e) {
    return R::error(yml + ": " + hal::opencv_error(e));
  }
  if (Status s = m.crop_.validate(); !s) return R::error(yml + ": " + s.message());
  if (!(m.angle_scale_ > 0)) return R::error(yml + ": angle_scale must be positive");
  auto net_text = read("cnn.yml");
  if (!net_text) return net_text.status();
  auto net = Cnn::parse(net_text.value(), dir + "/cnn.yml");
  if (!net) return net.status();
  m.net_ = std::move(net.value());
  if (m.net_.input_channels() != 1 || m.net_.input_height() != m.crop_.height || m.net_.input_width() != m.crop_.width)
    return R::error(dir + ": the network takes " + std::to_string(m.net_.input_width()) + "x" +
                    std::to_string(m.net_.input_height()) + ", the crop is " + std::to_string(m.crop_.width) + "x" +
                    std::to_string(m.crop_.height));
  if (m.net_.outputs() != kOutputCount) return R::error(dir + ": the network must give 7 outputs");
  m.out_.assign(kOutputCount, 0.f);
  return m;
}

void CnnFaceModel::classify(std::span<const float> crop, FaceEstimate& out) const noexcept {
  net_.forward(crop, out_);
  const auto o = [this](int i) { return static_cast<double>(out_[static_cast<std::size_t>(i)]); };
  out.smile = 1.0 / (1.0 + std::exp(o(0) - o(1)));
  out.smiling = o(1) > o(0);
  // Softmax over the pose logits, shifted by their largest for range.
  const double top = std::max(o(4), std::max(o(5), o(6)));
  double sum = 0;
  for (int c = 0; c < 3; ++c) sum += (out.pose.prob[static_cast<std::size_t>(c)] = std::exp(o(4 + c) - top));
  int best = 0;
  for (int c = 0; c < 3; ++c) {
    out.pose.prob[static_cast<std::size_t>(c)] /= sum;
    if (out.pose.prob[static_cast<std::size_t>(c)] > out.pose.prob[static_cast<std::size_t>(best)]) best = c;
  }
  out.pose.label = best;
  out.pose.yaw_deg = o(2) * angle_scale_;
  out.pose.pitch_deg = o(3) * angle_scale_;
}

}  // namespace rapport::perception::learning
