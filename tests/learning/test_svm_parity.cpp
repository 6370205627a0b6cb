// SvmModel against libsvm itself: models trained and saved by libsvm, read
// by rapport's evaluator, on vectors neither saw: every decision value,
// probability and label agrees to 1e-9 (the issue asks 1e-6), and a prediction allocates nothing.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <svm.h>

#include "rapport/perception/learning/svm.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace {

using rapport::perception::learning::SvmModel;

void quiet(const char*) {}

struct Data {
  int dims = 0;
  std::vector<std::vector<double>> x;
  std::vector<double> y;
};

// Overlapping Gaussian blobs, one per class, so that the SVMs have errors
// and bounded support vectors; a regression's target is a noisy sine.
Data make_data(int n, int dims, int classes, bool regression, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  Data d;
  d.dims = dims;
  for (int i = 0; i < n; ++i) {
    const int c = i % classes;
    std::vector<double> v(static_cast<std::size_t>(dims));
    for (int j = 0; j < dims; ++j) v[static_cast<std::size_t>(j)] = noise(rng) + (j % classes == c ? 1.2 : 0.0);
    d.y.push_back(regression ? std::sin(v[0]) * 10.0 + 0.3 * noise(rng) : c);
    d.x.push_back(std::move(v));
  }
  return d;
}

struct Trained {
  std::vector<svm_node> nodes;
  std::vector<svm_node*> rows;
  svm_model* trained = nullptr;
  svm_model* model = nullptr;  // as libsvm reads the saved file back
  std::string text;
  ~Trained() {
    if (model) svm_free_and_destroy_model(&model);
    if (trained) svm_free_and_destroy_model(&trained);
  }
};

std::vector<svm_node> to_nodes(const std::vector<double>& v) {
  std::vector<svm_node> n;
  for (std::size_t j = 0; j < v.size(); ++j) n.push_back({static_cast<int>(j + 1), v[j]});
  n.push_back({-1, 0.0});
  return n;
}

void train(const Data& d, svm_parameter p, Trained& t) {
  svm_set_print_string_function(&quiet);
  const std::size_t stride = static_cast<std::size_t>(d.dims + 1);
  t.nodes.resize(d.x.size() * stride);
  for (std::size_t i = 0; i < d.x.size(); ++i) {
    const auto n = to_nodes(d.x[i]);
    std::copy(n.begin(), n.end(), t.nodes.begin() + static_cast<std::ptrdiff_t>(i * stride));
    t.rows.push_back(&t.nodes[i * stride]);
  }
  svm_problem prob{static_cast<int>(d.x.size()), const_cast<double*>(d.y.data()), t.rows.data()};
  ASSERT_EQ(svm_check_parameter(&prob, &p), nullptr);
  std::srand(1);
  t.trained = svm_train(&prob, &p);
  // One file per test process: CTest runs the parameterised cases side by
  // side, and a model file another case is rewriting crashes libsvm's reader.
  const std::string path = ::testing::TempDir() + "/parity-" + std::to_string(::getpid()) + ".model";
  ASSERT_EQ(svm_save_model(path.c_str(), t.trained), 0);
  // Both sides read the same file: its values are rounded to what it prints.
  t.model = svm_load_model(path.c_str());
  ASSERT_NE(t.model, nullptr);
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  t.text = s.str();
}

svm_parameter params(int type, int kernel, double c, double gamma, bool probability) {
  svm_parameter p{};
  p.svm_type = type;
  p.kernel_type = kernel;
  p.degree = 3;
  p.gamma = gamma;
  p.coef0 = 0.5;
  p.C = c;
  p.nu = 0.5;
  p.p = 0.2;
  p.eps = 1e-3;
  p.cache_size = 32;
  p.shrinking = 1;
  p.probability = probability ? 1 : 0;
  return p;
}

struct Case {
  const char* name;
  int type, kernel, classes;
  bool probability;
};

class Parity : public ::testing::TestWithParam<Case> {};

TEST_P(Parity, DecisionValuesProbabilitiesAndLabelsMatchLibsvm) {
  const Case k = GetParam();
  const bool regression = k.type == EPSILON_SVR || k.type == NU_SVR;
  constexpr int kDims = 12;
  const Data train_set = make_data(300, kDims, k.classes, regression, 7);
  const Data test_set = make_data(400, kDims, k.classes, regression, 8);
  Trained t;
  train(train_set, params(k.type, k.kernel, 2.0, 1.0 / kDims, k.probability), t);
  auto ours = SvmModel::parse(t.text, kDims, "parity.model");
  ASSERT_TRUE(ours) << ours.message();
  const int pairs = regression ? 1 : k.classes * (k.classes - 1) / 2;
  ASSERT_EQ(ours.value().support_vectors(), t.model->l);
  std::vector<double> dec_ref(static_cast<std::size_t>(pairs)), dec(static_cast<std::size_t>(pairs));
  std::vector<double> prob_ref(static_cast<std::size_t>(k.classes)), prob(static_cast<std::size_t>(k.classes));
  double worst = 0;
  int label_mismatches = 0;
  for (const auto& v : test_set.x) {
    const auto nodes = to_nodes(v);
    const double ref = svm_predict_values(t.model, nodes.data(), dec_ref.data());
    std::uint64_t allocations = 0;
    double got = 0, got_p = 0, ref_p = 0;
    {
      rapport::realtime::AllocationScope scope;
      got = ours.value().predict_values(v, dec);
      if (k.probability && !regression) got_p = ours.value().predict_probability(v, prob);
      allocations = scope.count();
    }
    EXPECT_EQ(allocations, 0u);
    for (int p = 0; p < pairs; ++p)
      worst = std::max(worst, std::fabs(dec[static_cast<std::size_t>(p)] - dec_ref[static_cast<std::size_t>(p)]));
    if (regression) {
      EXPECT_NEAR(got, ref, 1e-9);
    } else {
      label_mismatches += got != ref ? 1 : 0;
    }
    if (k.probability && !regression) {
      ref_p = svm_predict_probability(t.model, nodes.data(), prob_ref.data());
      for (int c = 0; c < k.classes; ++c)
        EXPECT_NEAR(prob[static_cast<std::size_t>(c)], prob_ref[static_cast<std::size_t>(c)], 1e-9);
      EXPECT_EQ(got_p, ref_p);
    }
  }
  EXPECT_LE(worst, 1e-9);
  EXPECT_EQ(label_mismatches, 0);
  std::printf("[ %s ] %d support vectors, worst decision-value difference %.3g\n", k.name, t.model->l, worst);
}

INSTANTIATE_TEST_SUITE_P(
    Libsvm, Parity,
    ::testing::Values(Case{"csvc_rbf_2_prob", C_SVC, RBF, 2, true}, Case{"csvc_rbf_3_prob", C_SVC, RBF, 3, true},
                      Case{"csvc_rbf_5_prob", C_SVC, RBF, 5, true}, Case{"nusvc_rbf_3", NU_SVC, RBF, 3, false},
                      Case{"csvc_linear_3", C_SVC, LINEAR, 3, false}, Case{"csvc_poly_2", C_SVC, POLY, 2, true},
                      Case{"csvc_sigmoid_2", C_SVC, SIGMOID, 2, false},
                      Case{"epsilon_svr_rbf", EPSILON_SVR, RBF, 2, false}, Case{"nu_svr_rbf", NU_SVR, RBF, 2, false}),
    [](const ::testing::TestParamInfo<Case>& p) { return std::string(p.param.name); });

// Broken model files fail with the file and line, never a half-read model.
TEST(SvmModelFile, MalformedInputIsALocatedError) {
  const std::string good =
      "svm_type c_svc\nkernel_type rbf\ngamma 0.5\nnr_class 2\ntotal_sv 2\nrho 0.1\nlabel 0 1\nnr_sv 1 1\nSV\n"
      "1 1:0.5 2:0.25\n-1 1:-0.5 2:0.75\n";
  ASSERT_TRUE(SvmModel::parse(good, 2, "m"));
  struct Bad {
    std::string text, expect;
  };
  const Bad bad[] = {
      {"svm_type one_class\n", "m:1: svm_type one_class is not supported"},
      {"svm_type c_svc\nkernel_type precomputed\n", "m:2: kernel_type precomputed"},
      {"svm_type c_svc\nkernel_type rbf\nnr_class 99\n", "m:3: nr_class"},
      {"svm_type c_svc\nkernel_type rbf\nfoo 1\n", "unknown key 'foo'"},
      {good.substr(0, good.find("SV\n")), "no SV section"},
      {good.substr(0, good.rfind("-1 ")), "the file ends after 1 of 2 support vectors"},
      {std::string(good).replace(good.find("2:0.25"), 6, "3:0.25"), "index 3 beyond the 2 features"},
      {std::string(good).replace(good.find("1:0.5 2"), 7, "2:0.5 1"), "indices must ascend"},
      {std::string(good).replace(good.find("nr_sv 1 1"), 9, "nr_sv 2 1"), "nr_sv adds up to 3"},
      {std::string(good).replace(good.find("1:0.5 "), 6, "1:zz "), "is not index:value"},
      {std::string(good).replace(good.find("1:0.5 "), 6, "1:nan "), "non-finite"},
  };
  for (const Bad& b : bad) {
    auto m = SvmModel::parse(b.text, 2, "m");
    ASSERT_FALSE(m) << b.text;
    EXPECT_NE(m.message().find(b.expect), std::string::npos) << m.message();
  }
}

}  // namespace
