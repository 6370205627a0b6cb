// PCA, training and the model directory: rapport-train's pipeline on faces
// drawn so that the answer is known, a saved model that classifies as the
// trained one did, the same model from the same seed, and no allocation
// per classified face.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "rapport/perception/learning/face_model.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "train.hpp"

namespace {

namespace lrn = rapport::perception::learning;
namespace tools = rapport::tools;

// A 64x64 "face": a textured disc whose bright eye bar moves with yaw and
// pitch, and whose mouth is a curve that bends upward when smiling.
tools::FaceSample drawn_face(std::mt19937& rng, int i) {
  std::uniform_real_distribution<double> angle(-35.0, 35.0);
  tools::FaceSample s;
  s.smile = i % 2;
  s.yaw_deg = angle(rng);
  s.pitch_deg = angle(rng) * 0.5;
  cv::Mat m(64, 64, CV_8UC1);
  cv::randu(m, 40, 90);
  const int dx = static_cast<int>(std::lround(s.yaw_deg * 0.4)), dy = static_cast<int>(std::lround(-s.pitch_deg * 0.4));
  // Each face its own skin and head size, so that no two are duplicates.
  std::uniform_int_distribution<int> skin(110, 190), size(-3, 3);
  cv::ellipse(m, {32 + dx / 2, 34 + dy / 2}, {22 + size(rng), 28 + size(rng)}, 0, 0, 360, cv::Scalar(skin(rng)), -1);
  cv::rectangle(m, cv::Rect(18 + dx, 22 + dy, 28, 5), cv::Scalar(230), -1);
  cv::ellipse(m, {32 + dx, 46 + dy}, {10, s.smile ? 6 : 1}, 0, 0, 180, cv::Scalar(20), 2);
  cv::GaussianBlur(m, m, {3, 3}, 0.8);
  s.gray = m;
  s.face = {64.f / 12.f, 0.f, 64.f * 10.f / 12.f, 64.f};
  s.path = "drawn/" + std::to_string(i);
  return s;
}

std::vector<tools::FaceSample> drawn_set(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<tools::FaceSample> v;
  for (int i = 0; i < n; ++i) v.push_back(drawn_face(rng, i));
  return v;
}

tools::TrainOptions small_options(lrn::FaceTask task) {
  tools::TrainOptions o;
  o.task = task;
  o.components = 12;
  o.folds = 3;
  o.c = {4};
  o.gamma_scale = {0.5, 1};
  o.svr_epsilon_deg = 0.5;
  o.crop.width = 16;  // small crops keep the PCA fits quick
  o.crop.height = 20;
  return o;
}

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Pca, ComponentsAreOrthonormalSortedAndSignFixed) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1);
  Eigen::MatrixXd x(400, 6);
  for (int i = 0; i < 400; ++i)
    for (int j = 0; j < 6; ++j) x(i, j) = g(rng) * (6 - j) + 10.0 * j;  // variance falls with j
  auto p = lrn::fit_pca(x, 4, false);
  ASSERT_TRUE(p) << p.message();
  const Eigen::MatrixXd gram = p.value().basis * p.value().basis.transpose();
  EXPECT_LT((gram - Eigen::MatrixXd::Identity(4, 4)).cwiseAbs().maxCoeff(), 1e-6);
  for (int c = 0; c < 4; ++c) {
    Eigen::Index at = 0;
    p.value().basis.row(c).cwiseAbs().maxCoeff(&at);
    EXPECT_GT(p.value().basis(c, at), 0.0);
    EXPECT_EQ(at, c);  // the axes themselves, largest variance first
    if (c > 0) {
      EXPECT_GT(p.value().eigenvalues(c - 1), p.value().eigenvalues(c));
    }
  }
  EXPECT_NEAR(p.value().mean(3), 30.0, 1.0);
  // Whitened, every projected feature has unit variance on the data.
  auto w = lrn::fit_pca(x, 4, true);
  ASSERT_TRUE(w);
  const Eigen::MatrixXd f = (x.rowwise() - w.value().mean.transpose()) * w.value().basis.transpose();
  for (int c = 0; c < 4; ++c) EXPECT_NEAR((f.col(c).array().square().sum()) / 399.0, 1.0, 1e-3);
  EXPECT_FALSE(lrn::fit_pca(x, 7, false));
  EXPECT_FALSE(lrn::fit_pca(x.topRows(3), 4, false));
}

TEST(FaceModel, TrainsSavesLoadsAndClassifiesAsTrained) {
  const auto faces = drawn_set(240, 11);
  for (lrn::FaceTask task : {lrn::FaceTask::Smile, lrn::FaceTask::Pose}) {
    tools::TrainReport report;
    auto model = tools::train_face_model(faces, small_options(task), report);
    ASSERT_TRUE(model) << model.message();
    const lrn::FaceManifest& man = model.value().manifest();
    EXPECT_EQ(man.samples, 240);
    EXPECT_EQ(report.grid.size(), 2u);
    EXPECT_LE(report.duplicates, 12);
    if (task == lrn::FaceTask::Smile) {
      EXPECT_GE(man.cv_accuracy, 0.8);  // chance is 0.5
    } else {
      EXPECT_TRUE(model.value().has_angles());
      EXPECT_GE(man.cv_accuracy, 0.6);  // three bins of noisy drawn angles
      EXPECT_LE(man.cv_yaw_mae_deg, 6.0);
      EXPECT_LE(man.cv_pitch_mae_deg, 6.0);
    }
    const std::string dir = ::testing::TempDir() + "/model_" + lrn::to_string(task);
    std::filesystem::remove_all(dir);
    ASSERT_TRUE(model.value().save(dir));
    auto loaded = lrn::FaceModel::load(dir);
    ASSERT_TRUE(loaded) << loaded.message();
    EXPECT_EQ(loaded.value().manifest().cv_accuracy, man.cv_accuracy);
    EXPECT_EQ(loaded.value().crop().width, 16);
    lrn::FaceCropper cropper;
    ASSERT_TRUE(cropper.init(loaded.value().crop(), 64));
    std::vector<float> crop(static_cast<std::size_t>(loaded.value().crop().values()));
    const auto held_out = drawn_set(60, 12);
    int right = 0;
    for (const auto& f : held_out) {
      ASSERT_TRUE(cropper.crop(f.gray, f.face, crop));
      lrn::FaceResult a, b;
      model.value().classify(crop, a);
      {
        rapport::realtime::AllocationScope scope;
        loaded.value().classify(crop, b);
        EXPECT_EQ(scope.count(), 0u);
      }
      EXPECT_EQ(a.label, b.label);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(a.prob[static_cast<std::size_t>(c)], b.prob[static_cast<std::size_t>(c)], 1e-9);
      EXPECT_NEAR(a.yaw_deg, b.yaw_deg, 1e-9);
      EXPECT_NEAR(a.prob[0] + a.prob[1] + a.prob[2], 1.0, 1e-9);
      const int truth = task == lrn::FaceTask::Smile ? f.smile : lrn::pose_class(f.yaw_deg, f.pitch_deg);
      right += b.label == truth ? 1 : 0;
    }
    EXPECT_GE(right, task == lrn::FaceTask::Smile ? 48 : 33) << lrn::to_string(task);
  }
}

TEST(FaceModel, SameSeedSameModel) {
  const auto faces = drawn_set(120, 5);
  auto opt = small_options(lrn::FaceTask::Smile);
  tools::TrainReport r1, r2;
  auto a = tools::train_face_model(faces, opt, r1);
  auto b = tools::train_face_model(faces, opt, r2);
  ASSERT_TRUE(a && b);
  const std::string da = ::testing::TempDir() + "/same_a", db = ::testing::TempDir() + "/same_b";
  ASSERT_TRUE(a.value().save(da));
  ASSERT_TRUE(b.value().save(db));
  for (const char* f : {"model.yml", "pca.yml", "class.model"})
    EXPECT_EQ(slurp(da + "/" + f), slurp(db + "/" + f)) << f;
}

TEST(FaceModel, BadDirectoriesAreClearErrors) {
  auto none = lrn::FaceModel::load(::testing::TempDir() + "/no_such_model");
  ASSERT_FALSE(none);
  EXPECT_NE(none.message().find("model.yml: cannot open: No such file or directory"), std::string::npos)
      << none.message();
  // A model whose classifier lacks probability estimates, or whose PCA does not fit its crop.
  const auto faces = drawn_set(60, 2);
  auto opt = small_options(lrn::FaceTask::Smile);
  opt.folds = 2;
  tools::TrainReport r;
  auto m = tools::train_face_model(faces, opt, r);
  ASSERT_TRUE(m);
  const std::string dir = ::testing::TempDir() + "/broken";
  ASSERT_TRUE(m.value().save(dir));
  {
    std::string yml = slurp(dir + "/model.yml");
    yml.replace(yml.find("width: 16"), 9, "width: 17");
    std::ofstream(dir + "/model.yml") << yml;
  }
  auto bad = lrn::FaceModel::load(dir);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("the PCA expects 320 values, the crop gives 340"), std::string::npos) << bad.message();
}

}  // namespace
