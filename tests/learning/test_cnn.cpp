// rapport's Cnn against OpenCV's DNN module on the same weights: the same
// outputs to float rounding, for the face-cue shapes (flatten and global
// average pool); the file format round trip; located errors for broken
// networks; no allocation per forward pass.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "cnn_peer.hpp"
#include "rapport/perception/learning/builtin_models.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace {

using rapport::perception::learning::Cnn;

std::vector<float> random_input(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, 1.f);
  std::vector<float> v(static_cast<std::size_t>(n));
  for (float& x : v) x = g(rng);
  return v;
}

struct Shape {
  const char* name;
  std::vector<int> widths;
  int hw;
  bool gap;
};

class CnnParity : public ::testing::TestWithParam<Shape> {};

TEST_P(CnnParity, MatchesOpenCvDnn) {
  const Shape s = GetParam();
  auto cnn = Cnn::assemble(1, s.hw, s.hw, rapport::test::face_net_layers(s.widths, s.hw, 64, 7, s.gap, 3));
  ASSERT_TRUE(cnn) << cnn.message();
  cv::dnn::Net net = rapport::test::opencv_net(cnn.value());
  double worst = 0;
  for (unsigned k = 0; k < 20; ++k) {
    const auto in = random_input(s.hw * s.hw, 100 + k);
    std::vector<float> ours(7);
    {
      rapport::realtime::AllocationScope scope;
      cnn.value().forward(in, ours);
      EXPECT_EQ(scope.count(), 0u);
    }
    const int shape[] = {1, 1, s.hw, s.hw};
    net.setInput(cv::Mat(4, shape, CV_32F, const_cast<float*>(in.data())));
    const cv::Mat ref = net.forward().reshape(1, 1);
    ASSERT_EQ(ref.total(), 7u);
    for (int o = 0; o < 7; ++o) {
      const auto r = static_cast<double>(ref.at<float>(0, o));
      worst = std::max(worst,
                       std::fabs(static_cast<double>(ours[static_cast<std::size_t>(o)]) - r) / (1.0 + std::fabs(r)));
    }
  }
  EXPECT_LT(worst, 1e-4);
  std::printf("[ %s ] %lld multiply-adds, worst relative difference %.3g\n", s.name, cnn.value().multiply_adds(),
              worst);
}

INSTANTIATE_TEST_SUITE_P(FaceShapes, CnnParity,
                         ::testing::Values(Shape{"L_40x40_flatten", {8, 16, 32, 64}, 40, false},
                                           Shape{"M_32x32_flatten", {8, 16, 32, 64}, 32, false},
                                           Shape{"gap_32x32", {8, 16, 32}, 32, true}),
                         [](const ::testing::TestParamInfo<Shape>& p) { return std::string(p.param.name); });

// Writes a network the way the export does: OpenCV FileStorage.
std::string to_file_storage(const Cnn& cnn) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "input_channels" << cnn.input_channels() << "input_height" << cnn.input_height() << "input_width"
     << cnn.input_width();
  fs << "layers"
     << "[";
  for (const Cnn::Layer& l : cnn.layers()) {
    static constexpr const char* kNames[] = {"conv3x3", "maxpool2", "gap", "flatten", "linear"};
    fs << "{"
       << "type" << kNames[static_cast<int>(l.kind)] << "in" << l.in << "out" << l.out << "relu" << (l.relu ? 1 : 0);
    if (!l.weights.empty())
      fs << "weights" << cv::Mat(1, static_cast<int>(l.weights.size()), CV_32F, const_cast<float*>(l.weights.data()))
         << "bias" << cv::Mat(1, static_cast<int>(l.bias.size()), CV_32F, const_cast<float*>(l.bias.data()));
    fs << "}";
  }
  fs << "]";
  return fs.releaseAndGetString();
}

TEST(CnnFile, RoundTripAndLocatedErrors) {
  auto cnn = Cnn::assemble(1, 32, 32, rapport::test::face_net_layers({8, 16}, 32, 16, 3, false, 5));
  ASSERT_TRUE(cnn);
  const std::string text = to_file_storage(cnn.value());
  auto back = Cnn::parse(text, "net.yml");
  ASSERT_TRUE(back) << back.message();
  const auto in = random_input(32 * 32, 9);
  std::vector<float> a(3), b(3);
  cnn.value().forward(in, a);
  back.value().forward(in, b);
  for (int o = 0; o < 3; ++o) EXPECT_EQ(a[static_cast<std::size_t>(o)], b[static_cast<std::size_t>(o)]);

  auto broken = [&](std::string from, std::string to) {
    std::string t = text;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    auto r = Cnn::parse(t, "net.yml");
    EXPECT_FALSE(r);
    return r ? std::string() : r.message();
  };
  EXPECT_NE(broken("conv3x3", "conv5x5").find("net.yml: layer 0: type 'conv5x5'"), std::string::npos);
  EXPECT_NE(broken("input_height: 32", "input_height: 30").find("net.yml: cnn: layer 4 (linear): takes"),
            std::string::npos);
  std::vector<Cnn::Layer> wrong = rapport::test::face_net_layers({8, 16}, 32, 16, 3, false, 5);
  wrong[2].in = 9;
  auto w = Cnn::assemble(1, 32, 32, wrong);
  ASSERT_FALSE(w);
  EXPECT_NE(w.message().find("layer 2 (conv3x3): takes 9 channels, gets 8"), std::string::npos) << w.message();
  // A convolution after flatten, and no flat output at all.
  std::vector<Cnn::Layer> bad = rapport::test::face_net_layers({8}, 8, 4, 2, false, 1);
  std::swap(bad[1], bad[0]);
  EXPECT_FALSE(Cnn::assemble(1, 8, 8, bad));
  bad = rapport::test::face_net_layers({8}, 8, 4, 2, false, 1);
  bad.resize(1);
  auto none = Cnn::assemble(1, 8, 8, bad);
  ASSERT_FALSE(none);
  EXPECT_NE(none.message().find("flat outputs"), std::string::npos);
  bad = rapport::test::face_net_layers({8}, 8, 4, 2, false, 1);
  bad[0].weights[3] = NAN;
  EXPECT_FALSE(Cnn::assemble(1, 8, 8, bad));
}

// The shipped face-cue network gives what its trainer (PyTorch) gave on the
// inputs the trainer stored beside it.
TEST(ShippedCnn, MatchesItsTrainer) {
  const std::string dir = RAPPORT_SOURCE_DIR "/config/models/face-cnn";
  auto folder = rapport::perception::learning::CnnFaceModel::load(dir);
  ASSERT_TRUE(folder) << folder.message();
  auto builtin = rapport::perception::learning::load_cnn_face_model("", "face-cnn");
  ASSERT_TRUE(builtin) << builtin.message();
  cv::FileStorage fs(dir + "/reference.yml", cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat in, out;
  fs["inputs"] >> in;
  fs["outputs"] >> out;
  const int count = static_cast<int>(fs["count"]);
  const rapport::perception::learning::Cnn& net = builtin.value().net();
  const int n_in = net.input_height() * net.input_width();
  ASSERT_EQ(in.total(), static_cast<std::size_t>(count * n_in));
  ASSERT_EQ(out.total(), static_cast<std::size_t>(count * 7));
  double worst = 0;
  std::vector<float> got(7);
  for (int k = 0; k < count; ++k) {
    net.forward(std::span<const float>(in.ptr<float>() + k * n_in, static_cast<std::size_t>(n_in)), got);
    for (int o = 0; o < 7; ++o) {
      const auto r = static_cast<double>(out.ptr<float>()[k * 7 + o]);
      worst = std::max(worst,
                       std::fabs(static_cast<double>(got[static_cast<std::size_t>(o)]) - r) / (1.0 + std::fabs(r)));
    }
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_EQ(builtin.value().command(), folder.value().command());
  std::printf("[ face-cnn ] %d reference faces, worst relative difference %.3g\n", count, worst);
}

}  // namespace
