// The models in config/models: they load (built-in and from the folder),
// carry their manifest and citation, agree with libsvm on real faces, and
// rapport-train reproduces them from ../shared: the same cross-validated
// figures and the same files, byte for byte.
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <svm.h>

#include "face_sets.hpp"
#include "rapport/perception/learning/builtin_models.hpp"
#include "train.hpp"

namespace {

namespace lrn = rapport::perception::learning;
namespace tools = rapport::tools;

const std::string kModels = RAPPORT_SOURCE_DIR "/config/models";
const std::string kGenki = RAPPORT_SOURCE_DIR "/../shared/data/faces/genki4k";

bool genki_present() { return std::ifstream(kGenki + "/labels.csv").good(); }

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class Shipped : public ::testing::TestWithParam<const char*> {};

TEST_P(Shipped, LoadsWithItsManifest) {
  auto builtin = lrn::load_face_model("", GetParam());
  ASSERT_TRUE(builtin) << builtin.message();
  auto folder = lrn::load_face_model(kModels, GetParam());
  ASSERT_TRUE(folder) << folder.message();
  const lrn::FaceManifest& m = builtin.value().manifest();
  EXPECT_EQ(m.citation, "http://mplab.ucsd.edu, The MPLab GENKI-4K Dataset.");
  EXPECT_EQ(m.data.rfind("genki:", 0), 0u) << m.data;
  EXPECT_EQ(m.command.rfind("rapport-train ", 0), 0u) << m.command;
  EXPECT_GT(m.cv_accuracy, 0.5);
  EXPECT_EQ(m.samples, 3200);
  EXPECT_EQ(folder.value().manifest().cv_accuracy, m.cv_accuracy);
  EXPECT_EQ(builtin.value().task() == lrn::FaceTask::Pose, std::string(GetParam()) == "pose");
  EXPECT_EQ(builtin.value().has_angles(), std::string(GetParam()) == "pose");
}

// The evaluator against libsvm on the shipped classifier, fed GENKI's
// faces (random vectors of the same spread without ../shared).
TEST_P(Shipped, ClassifierAgreesWithLibsvm) {
  auto model = lrn::load_face_model(kModels, GetParam());
  ASSERT_TRUE(model) << model.message();
  const lrn::FaceModel& m = model.value();
  svm_model* ref = svm_load_model((kModels + "/" + GetParam() + "/class.model").c_str());
  ASSERT_NE(ref, nullptr);
  std::vector<std::vector<double>> vectors;
  if (genki_present()) {
    auto faces = tools::read_face_set(tools::FaceSetKind::Genki, kGenki, {});
    ASSERT_TRUE(faces) << faces.message();
    lrn::FaceCropper c;
    ASSERT_TRUE(c.init(m.crop(), 64));
    std::vector<float> crop(static_cast<std::size_t>(m.crop().values()));
    std::vector<double> scratch(crop.size());
    for (std::size_t i = 0; i < faces.value().size(); i += 16) {
      ASSERT_TRUE(c.crop(faces.value()[i].gray, faces.value()[i].face, crop));
      std::vector<double> v(static_cast<std::size_t>(m.pca().components()));
      m.pca().project(crop, scratch, v);
      vectors.push_back(std::move(v));
    }
  } else {
    std::mt19937 rng(4);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int i = 0; i < 200; ++i) {
      std::vector<double> v(static_cast<std::size_t>(m.pca().components()));
      for (double& x : v) x = g(rng);
      vectors.push_back(std::move(v));
    }
  }
  std::vector<double> p_ref(3), p(3);
  for (const auto& v : vectors) {
    std::vector<svm_node> nodes;
    for (std::size_t j = 0; j < v.size(); ++j) nodes.push_back({static_cast<int>(j + 1), v[j]});
    nodes.push_back({-1, 0.0});
    const double l_ref = svm_predict_probability(ref, nodes.data(), p_ref.data());
    const double l = m.classifier().predict_probability(v, p);
    EXPECT_EQ(l, l_ref);
    for (int c = 0; c < m.classifier().classes(); ++c)
      EXPECT_NEAR(p[static_cast<std::size_t>(c)], p_ref[static_cast<std::size_t>(c)], 1e-9);
  }
  svm_free_and_destroy_model(&ref);
}

TEST_P(Shipped, RetrainingReproducesIt) {
  if (!genki_present()) GTEST_SKIP() << "../shared/data/faces/genki4k not present";
#ifdef RAPPORT_SANITIZER
  GTEST_SKIP() << "retraining is minutes of libsvm and Eigen: the release suite runs it";
#endif
  const std::string dir = kModels + "/" + GetParam();
  auto shipped = lrn::FaceModel::load(dir);
  ASSERT_TRUE(shipped) << shipped.message();
  const lrn::FaceModel& s = shipped.value();
  const lrn::FaceManifest& m = s.manifest();
  tools::TrainOptions opt;
  opt.task = s.task();
  opt.crop = s.crop();
  opt.components = s.pca().components();
  opt.whiten = s.pca().whitened;
  opt.angles = s.has_angles();
  opt.folds = m.folds;
  opt.seed = static_cast<unsigned>(m.seed);
  const double k = opt.components;
  // The grid points the manifest says were chosen; the epsilon from the command.
  opt.class_points = {{m.c, m.gamma * k}};
  if (s.has_angles()) {
    opt.angle_points = {{m.yaw_c, m.yaw_gamma * k}};
    if (m.pitch_c != m.yaw_c || m.pitch_gamma != m.yaw_gamma)
      opt.angle_points.emplace_back(m.pitch_c, m.pitch_gamma * k);
    const std::size_t at = m.command.find("--epsilon ");
    if (at != std::string::npos) opt.svr_epsilon_deg = std::stod(m.command.substr(at + 10));
  }
  opt.data = m.data;
  opt.command = m.command;
  auto faces = tools::read_face_set(tools::FaceSetKind::Genki, kGenki, {});
  ASSERT_TRUE(faces) << faces.message();
  tools::TrainReport report;
  auto again = tools::train_face_model(faces.value(), opt, report);
  ASSERT_TRUE(again) << again.message();
  const lrn::FaceManifest& a = again.value().manifest();
  EXPECT_DOUBLE_EQ(a.cv_accuracy, m.cv_accuracy);
  if (s.has_angles()) {
    EXPECT_NEAR(a.cv_yaw_mae_deg, m.cv_yaw_mae_deg, 1e-9);
    EXPECT_NEAR(a.cv_pitch_mae_deg, m.cv_pitch_mae_deg, 1e-9);
  }
  const std::string out = ::testing::TempDir() + "/retrained_" + GetParam();
  ASSERT_TRUE(again.value().save(out));
  std::vector<std::string> files = {"pca.yml", "class.model"};
  if (s.has_angles()) files.insert(files.end(), {"yaw.model", "pitch.model"});
  for (const std::string& f : files) EXPECT_TRUE(slurp(out + "/" + f) == slurp(dir + "/" + f)) << f << " differs";
}

INSTANTIATE_TEST_SUITE_P(Models, Shipped, ::testing::Values("pose", "smile"),
                         [](const ::testing::TestParamInfo<const char*>& p) { return std::string(p.param); });

}  // namespace
