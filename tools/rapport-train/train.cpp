#include "train.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <svm.h>
#include <unistd.h>

namespace rapport::tools {

namespace lrn = perception::learning;

namespace {

void quiet(const char*) {}

// libsvm's problem over rows of a dense feature matrix, with every feature
// present (1-based indices) so the saved model is dense too.
class Problem {
 public:
  Problem(const Eigen::MatrixXd& x, const std::vector<double>& y) : y_(y) {
    const Eigen::Index n = x.rows(), d = x.cols();
    nodes_.resize(static_cast<std::size_t>(n * (d + 1)));
    rows_.resize(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      svm_node* row = &nodes_[static_cast<std::size_t>(i * (d + 1))];
      for (Eigen::Index j = 0; j < d; ++j) row[j] = {static_cast<int>(j + 1), x(i, j)};
      row[d] = {-1, 0.0};
      rows_[static_cast<std::size_t>(i)] = row;
    }
    prob_.l = static_cast<int>(n);
    prob_.y = y_.data();
    prob_.x = rows_.data();
  }
  const svm_problem& get() const { return prob_; }
  svm_node* row(std::size_t i) const { return rows_[i]; }

 private:
  std::vector<double> y_;
  std::vector<svm_node> nodes_;
  std::vector<svm_node*> rows_;
  svm_problem prob_{};
};

struct ModelDeleter {
  void operator()(svm_model* m) const { svm_free_and_destroy_model(&m); }
};
using ModelPtr = std::unique_ptr<svm_model, ModelDeleter>;

svm_parameter parameters(bool regression, double c, double gamma, double epsilon, bool probability) {
  svm_parameter p{};
  p.svm_type = regression ? EPSILON_SVR : C_SVC;
  p.kernel_type = RBF;
  p.gamma = gamma;
  p.C = c;
  p.p = epsilon;
  p.eps = 1e-3;
  p.cache_size = 256;
  p.shrinking = 1;
  p.probability = probability ? 1 : 0;
  return p;
}

Result<ModelPtr> fit(const Problem& prob, const svm_parameter& p, unsigned seed) {
  if (const char* e = svm_check_parameter(&prob.get(), &p)) return Result<ModelPtr>::error(std::string("libsvm: ") + e);
  // libsvm draws its probability folds from rand(): seed it for every fit.
  std::srand(seed);
  return ModelPtr(svm_train(&prob.get(), &p));
}

// libsvm saves to a path only.
Result<std::string> model_text(const svm_model* m) {
  char tmpl[] = "/tmp/rapport-train-XXXXXX";
  const int fd = mkstemp(tmpl);
  if (fd < 0) return Result<std::string>::error("cannot create a temporary file");
  close(fd);
  const bool saved = svm_save_model(tmpl, m) == 0;
  std::ifstream in(tmpl);
  std::ostringstream s;
  s << in.rdbuf();
  std::filesystem::remove(tmpl);
  if (!saved) return Result<std::string>::error("libsvm could not save the model");
  return s.str();
}

// Each sample's fold: the groups shuffled from the seed (the same on every
// platform) and dealt round-robin, so that a group stays in one fold.
std::vector<int> folds_of(const std::vector<int>& group, int k, unsigned seed) {
  std::vector<int> roots;
  for (std::size_t i = 0; i < group.size(); ++i)
    if (group[i] == static_cast<int>(i)) roots.push_back(static_cast<int>(i));
  std::mt19937 rng(seed);
  for (std::size_t i = roots.size() - 1; i > 0; --i) std::swap(roots[i], roots[rng() % static_cast<unsigned>(i + 1)]);
  std::vector<int> fold_of_root(group.size(), 0);
  for (std::size_t i = 0; i < roots.size(); ++i)
    fold_of_root[static_cast<std::size_t>(roots[i])] = static_cast<int>(i % static_cast<std::size_t>(k));
  std::vector<int> fold(group.size());
  for (std::size_t i = 0; i < group.size(); ++i) fold[i] = fold_of_root[static_cast<std::size_t>(group[i])];
  return fold;
}

Eigen::MatrixXd project_rows(const lrn::Pca& pca, const Eigen::MatrixXd& x) {
  return (x.rowwise() - pca.mean.transpose()) * pca.basis.transpose();
}

Eigen::MatrixXd select(const Eigen::MatrixXd& x, const std::vector<int>& rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), x.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = x.row(rows[i]);
  return out;
}

std::vector<double> select(const std::vector<double>& y, const std::vector<int>& rows) {
  std::vector<double> out;
  out.reserve(rows.size());
  for (int r : rows) out.push_back(y[static_cast<std::size_t>(r)]);
  return out;
}

}  // namespace

std::vector<int> duplicate_groups(const std::vector<FaceSample>& samples) {
  const auto n = static_cast<Eigen::Index>(samples.size());
  Eigen::MatrixXd small(n, 256);
  for (Eigen::Index i = 0; i < n; ++i) {
    cv::Mat s;
    cv::resize(samples[static_cast<std::size_t>(i)].gray, s, {16, 16}, 0, 0, cv::INTER_AREA);
    for (int k = 0; k < 256; ++k) small(i, k) = s.data[k];
    small.row(i).array() -= small.row(i).mean();
    small.row(i) /= small.row(i).norm() + 1e-9;
  }
  const Eigen::MatrixXd corr = small * small.transpose();
  std::vector<int> parent(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) parent[static_cast<std::size_t>(i)] = static_cast<int>(i);
  const auto find = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i)
      i = parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    return i;
  };
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j)
      if (corr(i, j) > 0.985) parent[static_cast<std::size_t>(find(static_cast<int>(i)))] = find(static_cast<int>(j));
  std::vector<int> group(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) group[static_cast<std::size_t>(i)] = find(static_cast<int>(i));
  return group;
}

Result<lrn::FaceModel> train_face_model(const std::vector<FaceSample>& samples, const TrainOptions& opt,
                                        TrainReport& report) {
  using R = Result<lrn::FaceModel>;
  svm_set_print_string_function(&quiet);
  const bool pose = opt.task == lrn::FaceTask::Pose;
  const int k = opt.components > 0 ? opt.components : (pose ? 50 : 100);
  if (opt.folds < 2) return R::error("folds: at least 2");
  if (opt.c.empty() || opt.gamma_scale.empty()) return R::error("an empty grid");
  // Crops and labels.
  lrn::FaceCropper cropper;
  int widest = 1;
  for (const FaceSample& s : samples) widest = std::max(widest, s.gray.cols);
  if (Status st = cropper.init(opt.crop, widest); !st) return st;
  const int d = opt.crop.values();
  Eigen::MatrixXd x(static_cast<Eigen::Index>(samples.size()), d);
  std::vector<double> label, yaw, pitch;
  std::vector<float> buf(static_cast<std::size_t>(d));
  Eigen::Index n = 0;
  for (const FaceSample& s : samples) {
    if (s.face.width <= 0) return R::error(s.path + ": no face rectangle (training needs crop sets)");
    if (pose ? std::isnan(s.yaw_deg) || std::isnan(s.pitch_deg) : s.smile < 0)
      return R::error(s.path + ": no " + std::string(lrn::to_string(opt.task)) + " label");
    if (!cropper.crop(s.gray, s.face, buf)) return R::error(s.path + ": the face cannot be cropped");
    x.row(n++) = Eigen::Map<const Eigen::VectorXf>(buf.data(), d).cast<double>().transpose();
    label.push_back(pose ? lrn::pose_class(s.yaw_deg, s.pitch_deg) : s.smile);
    yaw.push_back(s.yaw_deg);
    pitch.push_back(s.pitch_deg);
  }
  const int total = static_cast<int>(n);
  if (total < 4 * opt.folds)
    return R::error("too few faces (" + std::to_string(total) + ") for " + std::to_string(opt.folds) + " folds");
  const std::vector<int> group = duplicate_groups(samples);
  report.duplicates = 0;
  for (std::size_t i = 0; i < group.size(); ++i) report.duplicates += group[i] != static_cast<int>(i) ? 1 : 0;
  const std::vector<int> fold = folds_of(group, opt.folds, opt.seed);
  const bool angles = pose && opt.angles;
  // Cross-validation: per fold, PCA on the training part, then every grid point.
  report.grid.clear();
  auto add_point = [&](double c, double g, bool cls, bool reg) {
    for (GridPoint& p : report.grid)
      if (p.c == c && p.gamma == g / k) {
        if (cls) p.accuracy = 0;
        if (reg) p.yaw_mae = p.pitch_mae = 0;
        return;
      }
    report.grid.push_back({c, g / k, cls ? 0.0 : -1.0, reg ? 0.0 : -1.0, reg ? 0.0 : -1.0});
  };
  for (int model = 0; model < (angles ? 2 : 1); ++model) {
    const auto& points = model == 0 ? opt.class_points : opt.angle_points;
    if (!points.empty()) {
      for (const auto& [c, g] : points) add_point(c, g, model == 0, model == 1);
    } else {
      for (double c : opt.c)
        for (double g : opt.gamma_scale) add_point(c, g, model == 0, model == 1);
    }
  }
  for (int f = 0; f < opt.folds; ++f) {
    std::vector<int> tr, te;
    for (int i = 0; i < total; ++i) (fold[static_cast<std::size_t>(i)] == f ? te : tr).push_back(i);
    auto pca = lrn::fit_pca(select(x, tr), k, opt.whiten);
    if (!pca) return pca.status();
    const Eigen::MatrixXd ftr = project_rows(pca.value(), select(x, tr)),
                          fte = project_rows(pca.value(), select(x, te));
    const Problem test(fte, select(label, te));
    const Problem cls(ftr, select(label, tr));
    std::unique_ptr<Problem> reg_yaw, reg_pitch;
    if (angles) {
      reg_yaw = std::make_unique<Problem>(ftr, select(yaw, tr));
      reg_pitch = std::make_unique<Problem>(ftr, select(pitch, tr));
    }
    for (GridPoint& g : report.grid) {
      if (g.accuracy >= 0) {
        auto m = fit(cls, parameters(false, g.c, g.gamma, 0, false), opt.seed);
        if (!m) return m.status();
        int right = 0;
        for (std::size_t i = 0; i < te.size(); ++i)
          right += svm_predict(m.value().get(), test.row(i)) == label[static_cast<std::size_t>(te[i])] ? 1 : 0;
        g.accuracy += static_cast<double>(right) / total;
      }
      for (int a = 0; a < (g.yaw_mae >= 0 ? 2 : 0); ++a) {
        auto r = fit(a == 0 ? *reg_yaw : *reg_pitch, parameters(true, g.c, g.gamma, opt.svr_epsilon_deg, false),
                     opt.seed);
        if (!r) return r.status();
        const std::vector<double>& truth = a == 0 ? yaw : pitch;
        double err = 0;
        for (std::size_t i = 0; i < te.size(); ++i)
          err += std::fabs(svm_predict(r.value().get(), test.row(i)) - truth[static_cast<std::size_t>(te[i])]);
        (a == 0 ? g.yaw_mae : g.pitch_mae) += err / total;
      }
    }
    if (opt.progress) opt.progress("fold " + std::to_string(f + 1) + "/" + std::to_string(opt.folds) + " done");
  }
  report.best_class = report.best_yaw = report.best_pitch = GridPoint{};
  for (const GridPoint& g : report.grid) {
    if (g.accuracy > report.best_class.accuracy) report.best_class = g;
    if (g.yaw_mae >= 0 && (report.best_yaw.yaw_mae < 0 || g.yaw_mae < report.best_yaw.yaw_mae)) report.best_yaw = g;
    if (g.pitch_mae >= 0 && (report.best_pitch.pitch_mae < 0 || g.pitch_mae < report.best_pitch.pitch_mae))
      report.best_pitch = g;
  }
  // The model: PCA and SVMs on every face, at the chosen grid points.
  auto pca = lrn::fit_pca(x, k, opt.whiten);
  if (!pca) return pca.status();
  const Eigen::MatrixXd features = project_rows(pca.value(), x);
  // libsvm's models point into their problem's vectors: keep it alive.
  const Problem all(features, label);
  auto cls = fit(all, parameters(false, report.best_class.c, report.best_class.gamma, 0, true), opt.seed);
  if (!cls) return cls.status();
  auto cls_text = model_text(cls.value().get());
  if (!cls_text) return cls_text.status();
  std::optional<std::string> yaw_text, pitch_text;
  const Problem py(features, yaw), pp(features, pitch);
  if (angles) {
    auto my = fit(py, parameters(true, report.best_yaw.c, report.best_yaw.gamma, opt.svr_epsilon_deg, false), opt.seed);
    auto mp = fit(pp, parameters(true, report.best_pitch.c, report.best_pitch.gamma, opt.svr_epsilon_deg, false),
                  opt.seed);
    if (!my) return my.status();
    if (!mp) return mp.status();
    auto ty = model_text(my.value().get());
    auto tp = model_text(mp.value().get());
    if (!ty) return ty.status();
    if (!tp) return tp.status();
    yaw_text = std::move(ty.value());
    pitch_text = std::move(tp.value());
  }
  lrn::FaceManifest man;
  man.data = opt.data;
  man.command = opt.command;
  man.citation = "http://mplab.ucsd.edu, The MPLab GENKI-4K Dataset.";
  man.seed = static_cast<int>(opt.seed);
  man.folds = opt.folds;
  man.samples = total;
  man.c = report.best_class.c;
  man.gamma = report.best_class.gamma;
  man.cv_accuracy = report.best_class.accuracy;
  if (angles) {
    man.yaw_c = report.best_yaw.c;
    man.yaw_gamma = report.best_yaw.gamma;
    man.pitch_c = report.best_pitch.c;
    man.pitch_gamma = report.best_pitch.gamma;
    man.cv_yaw_mae_deg = report.best_yaw.yaw_mae;
    man.cv_pitch_mae_deg = report.best_pitch.pitch_mae;
  }
  return lrn::FaceModel::assemble(opt.task, opt.crop, std::move(pca.value()), std::move(cls_text.value()),
                                  std::move(yaw_text), std::move(pitch_text), std::move(man));
}

}  // namespace rapport::tools
