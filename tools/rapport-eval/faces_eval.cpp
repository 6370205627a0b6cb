#include "faces_eval.hpp"

#include <cmath>
#include <cstdio>
#include <optional>

#include <opencv2/imgcodecs.hpp>

#include "rapport/perception/faces/face_detector.hpp"
#include "rapport/perception/learning/face_estimator.hpp"
#include "rapport/perception/people/projection.hpp"

namespace rapport::eval {

namespace lrn = perception::learning;

namespace {

// Places the face in a head-and-shoulders image with rapport's face
// detector (no depth: a plain image), and turns its box into the
// brow-to-chin face the models are trained on, by the body model's
// conventions. Unplaced: an empty rect.
class FacePlacer {
 public:
  Status init(cv::Size size) {
    perception::FaceDetectorConfig c;
    c.depth_gate = false;
    c.upscale_small_faces = false;
    // A focal length that turns the working range into 24 px .. the image height.
    const double focal = 0.9 * size.height * 0.5 / static_cast<double>(c.face_width_m);
    c.min_distance_m = 0.5f;
    c.max_distance_m = static_cast<float>(focal * static_cast<double>(c.face_width_m) / 24.0) + 0.01f;
    size_ = size;
    box_width_m_ = c.face_width_m;
    return detector_.init(c, size, focal);
  }
  cv::Size size() const noexcept { return size_; }

  cv::Rect2f place(const cv::Mat& gray) {
    const auto found = detector_.detect(gray, {}, {});
    if (found.empty()) return {};
    const cv::Rect& box = found.front().rect;  // the largest
    const perception::BodyModel body;
    const float px_per_m = static_cast<float>(box.width) / box_width_m_;
    const float w = body.face_width_m * px_per_m, h = body.face_height_m * px_per_m;
    const float cx = static_cast<float>(box.x) + 0.5f * static_cast<float>(box.width);
    const float cy = static_cast<float>(box.y) + 0.5f * static_cast<float>(box.height) +
                     (body.face_below_head_m - body.detector_box_below_head_m) * px_per_m;
    return {cx - 0.5f * w, cy - 0.5f * h, w, h};
  }

 private:
  perception::FaceDetector detector_;
  cv::Size size_{};
  float box_width_m_ = 0.f;
};

}  // namespace

double FacesScore::accuracy() const noexcept {
  int right = 0;
  for (int c = 0; c < classes; ++c) right += confusion[static_cast<std::size_t>(c)][static_cast<std::size_t>(c)];
  return n > 0 ? static_cast<double>(right) / n : 0.0;
}

nlohmann::ordered_json FacesScore::to_json() const {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  const auto task = classes == lrn::kPoseClasses ? lrn::FaceTask::Pose : lrn::FaceTask::Smile;
  j["accuracy"] = accuracy();
  nlohmann::ordered_json per = nlohmann::ordered_json::object(), conf = nlohmann::ordered_json::object();
  for (int t = 0; t < classes; ++t) {
    const auto& row = confusion[static_cast<std::size_t>(t)];
    int total = 0;
    nlohmann::ordered_json r = nlohmann::ordered_json::object();
    for (int p = 0; p < classes; ++p) {
      total += row[static_cast<std::size_t>(p)];
      r[lrn::class_name(task, p)] = row[static_cast<std::size_t>(p)];
    }
    total += row[3];
    r["unplaced"] = row[3];
    per[lrn::class_name(task, t)] = total > 0
                                        ? nlohmann::ordered_json(static_cast<double>(row[static_cast<std::size_t>(t)]) /
                                                                 total)
                                        : nlohmann::ordered_json(nullptr);
    conf[lrn::class_name(task, t)] = std::move(r);
  }
  j["per_class"] = std::move(per);
  j["confusion"] = std::move(conf);
  j["yaw_mae_deg"] = angle_n > 0 ? nlohmann::ordered_json(yaw_abs_sum / angle_n) : nlohmann::ordered_json(nullptr);
  j["pitch_mae_deg"] = angle_n > 0 ? nlohmann::ordered_json(pitch_abs_sum / angle_n) : nlohmann::ordered_json(nullptr);
  j["frontal_accuracy"] = frontal_n > 0 ? nlohmann::ordered_json(static_cast<double>(frontal_right) / frontal_n)
                                        : nlohmann::ordered_json(nullptr);
  j["unplaced"] = unplaced;
  j["n"] = n;
  return j;
}

Result<FacesScore> evaluate_faces(const FacesOptions& opt) {
  using R = Result<FacesScore>;
  const char* name = lrn::to_string(opt.task);
  lrn::FaceEstimator estimator;
  int estimator_width = 0;
  FacesScore s;
  s.classes = lrn::class_count(opt.task);
  FacePlacer placer;
  for (const std::string& dir : opt.dirs) {
    auto samples = tools::read_face_set(opt.set, dir, {});
    if (!samples) return samples.status();
    if (opt.set == tools::FaceSetKind::Genki)
      s.model_note = "the shipped models were trained on GENKI: scores on it are training-set figures; model.yml "
                     "has the cross-validated ones";
    for (const tools::FaceSample& f : samples.value()) {
      int truth = -1;
      if (opt.task == lrn::FaceTask::Smile) {
        truth = f.smile;
      } else if (!std::isnan(f.yaw_deg)) {
        truth = lrn::pose_class(f.yaw_deg, f.pitch_deg);
      } else if (f.frontal >= 0) {
        truth = f.frontal ? 0 : 2;  // straight is A; left, right and up are turned away
      }
      if (truth < 0) continue;
      ++s.n;
      cv::Rect2f face = f.face;
      if (face.width <= 0) {
        if (placer.size() != f.gray.size())
          if (Status st = placer.init(f.gray.size()); !st) return st;
        face = placer.place(f.gray);
      }
      if (estimator_width == 0 || estimator_width < f.gray.cols) {
        const Status st = estimator_width == 0 ? estimator.init(opt.models_dir, opt.method, f.gray.cols)
                                               : estimator.widen(f.gray.cols);
        if (!st) return st;
        estimator_width = f.gray.cols;
      }
      lrn::FaceEstimate e;
      const bool placed = face.width > 0 && estimator.estimate(f.gray, face, e);
      auto& row = s.confusion[static_cast<std::size_t>(truth)];
      const bool frontal_truth = truth == 0;
      const bool labelled_frontal = opt.task == lrn::FaceTask::Pose;
      if (!placed) {
        ++s.unplaced;
        ++row[3];
        if (labelled_frontal) ++s.frontal_n;  // an unplaced face counts as wrong
        continue;
      }
      lrn::FaceResult r = e.pose;
      if (opt.task == lrn::FaceTask::Smile) r.label = e.smiling ? 1 : 0;
      if (!opt.dump_dir.empty())
        cv::imwrite(opt.dump_dir + "/" + std::to_string(s.n) + "_t" + std::to_string(truth) + "_p" +
                        std::to_string(r.label) + ".png",
                    estimator.last_crop());
      ++row[static_cast<std::size_t>(r.label)];
      if (labelled_frontal) {
        ++s.frontal_n;
        s.frontal_right += (r.label == 0) == frontal_truth ? 1 : 0;
      }
      if (estimator.has_angles() && opt.task == lrn::FaceTask::Pose && !std::isnan(f.yaw_deg)) {
        s.yaw_abs_sum += std::fabs(r.yaw_deg - f.yaw_deg);
        s.pitch_abs_sum += std::fabs(r.pitch_deg - f.pitch_deg);
        ++s.angle_n;
      }
    }
  }
  if (s.n == 0) return R::error("no labelled faces for the " + std::string(name) + " task");
  return s;
}

void print_faces(const FacesOptions& opt, const FacesScore& s) {
  const auto task = opt.task;
  std::printf("task %s: %d faces, %d unplaced, accuracy %.4f\n", lrn::to_string(task), s.n, s.unplaced, s.accuracy());
  std::printf("%-12s", "truth\\pred");
  for (int p = 0; p < s.classes; ++p) std::printf(" %11s", lrn::class_name(task, p));
  std::printf(" %11s %9s\n", "unplaced", "accuracy");
  for (int t = 0; t < s.classes; ++t) {
    const auto& row = s.confusion[static_cast<std::size_t>(t)];
    int total = row[3];
    std::printf("%-12s", lrn::class_name(task, t));
    for (int p = 0; p < s.classes; ++p) {
      std::printf(" %11d", row[static_cast<std::size_t>(p)]);
      total += row[static_cast<std::size_t>(p)];
    }
    std::printf(" %11d %9.4f\n", row[3],
                total > 0 ? static_cast<double>(row[static_cast<std::size_t>(t)]) / total : 0.0);
  }
  if (s.angle_n > 0)
    std::printf("yaw MAE %.2f deg, pitch MAE %.2f deg (%d faces)\n", s.yaw_abs_sum / s.angle_n,
                s.pitch_abs_sum / s.angle_n, s.angle_n);
  if (s.frontal_n > 0)
    std::printf("frontal (A) vs not: accuracy %.4f (%d faces)\n", static_cast<double>(s.frontal_right) / s.frontal_n,
                s.frontal_n);
  if (!s.model_note.empty()) std::printf("note: %s\n", s.model_note.c_str());
}

}  // namespace rapport::eval
