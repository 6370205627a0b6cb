// The face cues' per-face work beside its peers: rapport's allocation-free
// evaluator of the shipped libsvm models next to libsvm's own
// svm_predict_probability on the same feature vectors; the face cue's whole
// per-face estimate (head pose + smile) by either method; and the face-cue
// CNN's forward pass beside OpenCV's DNN module; allocations per iteration.
// Faces are GENKI crops when ../shared is present, else random 64x64 images
// (same cost: the work does not depend on the pixels). One thread.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>
#include <svm.h>

#include "cnn_peer.hpp"
#include "rapport/perception/learning/builtin_models.hpp"
#include "rapport/perception/learning/face_estimator.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace {

namespace lrn = rapport::perception::learning;

const lrn::FaceModel& model(const char* name) {
  static std::vector<std::pair<std::string, lrn::FaceModel>> cache;
  for (auto& [n, m] : cache)
    if (n == name) return m;
  auto m = lrn::load_face_model("", name);
  if (!m) {
    std::fprintf(stderr, "%s\n", m.message().c_str());
    std::abort();
  }
  cache.emplace_back(name, std::move(m.value()));
  return cache.back().second;
}

// 64 faces, 64x64 grey.
const std::vector<cv::Mat>& faces() {
  static std::vector<cv::Mat> out;
  if (!out.empty()) return out;
  const std::string dir = RAPPORT_SOURCE_DIR "/../shared/data/faces/genki4k";
  std::ifstream labels(dir + "/labels.csv");
  std::string line;
  std::getline(labels, line);
  while (out.size() < 64 && std::getline(labels, line)) {
    cv::Mat m = cv::imread(dir + "/images/" + line.substr(0, line.find(',')), cv::IMREAD_GRAYSCALE);
    if (!m.empty()) out.push_back(m);
  }
  std::mt19937 rng(1);
  while (out.size() < 64) {
    cv::Mat m(64, 64, CV_8UC1);
    cv::randu(m, 0, 256);
    out.push_back(m);
  }
  return out;
}

const cv::Rect2f kFace{64.f / 12.f, 0.f, 64.f * 10.f / 12.f, 64.f};

// The PCA features of every face under `m`.
std::vector<std::vector<double>> features(const lrn::FaceModel& m) {
  lrn::FaceCropper c;
  if (!c.init(m.crop(), 64)) std::abort();
  std::vector<float> crop(static_cast<std::size_t>(m.crop().values()));
  std::vector<double> scratch(crop.size());
  std::vector<std::vector<double>> out;
  for (const cv::Mat& f : faces()) {
    if (!c.crop(f, kFace, crop)) std::abort();
    std::vector<double> v(static_cast<std::size_t>(m.pca().components()));
    m.pca().project(crop, scratch, v);
    out.push_back(std::move(v));
  }
  return out;
}

// libsvm reads the same file the evaluator was built from.
svm_model* libsvm_model(const char* name) {
  const std::string path = std::string(RAPPORT_SOURCE_DIR "/config/models/") + name + "/class.model";
  svm_model* m = svm_load_model(path.c_str());
  if (!m) std::abort();
  return m;
}

void report_allocations(benchmark::State& state, std::uint64_t allocations) {
  state.counters["allocs/iter"] = benchmark::Counter(static_cast<double>(allocations) /
                                                     static_cast<double>(state.iterations()));
}

void BM_Classifier_Rapport(benchmark::State& state, const char* name) {
  const lrn::FaceModel& m = model(name);
  const auto f = features(m);
  std::vector<double> prob(3);
  std::size_t i = 0;
  rapport::realtime::AllocationScope scope;
  for (auto _ : state) {
    benchmark::DoNotOptimize(m.classifier().predict_probability(f[i++ % f.size()], prob));
  }
  report_allocations(state, scope.count());
  state.counters["support_vectors"] = m.classifier().support_vectors();
}

void BM_Classifier_Libsvm(benchmark::State& state, const char* name) {
  const lrn::FaceModel& m = model(name);
  const auto f = features(m);
  svm_model* lm = libsvm_model(name);
  std::vector<std::vector<svm_node>> nodes;
  for (const auto& v : f) {
    std::vector<svm_node> n;
    for (std::size_t j = 0; j < v.size(); ++j) n.push_back({static_cast<int>(j + 1), v[j]});
    n.push_back({-1, 0.0});
    nodes.push_back(std::move(n));
  }
  std::vector<double> prob(3);
  std::size_t i = 0;
  rapport::realtime::AllocationScope scope;
  for (auto _ : state) {
    benchmark::DoNotOptimize(svm_predict_probability(lm, nodes[i++ % nodes.size()].data(), prob.data()));
  }
  report_allocations(state, scope.count());
  svm_free_and_destroy_model(&lm);
}

// The face cue's whole estimate of one face (crop, then PCA and every SVM,
// or the network): what the Cues stage spends per face, by method.
void BM_FaceEstimate(benchmark::State& state, lrn::FaceMethod method) {
  lrn::FaceEstimator estimator;
  if (!estimator.init("", method, 64)) std::abort();
  lrn::FaceEstimate e;
  std::size_t i = 0;
  // Each iteration's time, for the p99 the target is stated in.
  std::vector<double> us(1u << 18);
  std::size_t timed = 0;
  rapport::realtime::AllocationScope scope;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    estimator.estimate(faces()[i++ % faces().size()], kFace, e);
    benchmark::DoNotOptimize(e);
    us[timed++ % us.size()] = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  }
  report_allocations(state, scope.count());
  us.resize(std::min(timed, us.size()));
  std::sort(us.begin(), us.end());
  if (!us.empty()) state.counters["p99_us"] = us[us.size() * 99 / 100];
}
BENCHMARK_CAPTURE(BM_FaceEstimate, pca_svm, lrn::FaceMethod::PcaSvm);
BENCHMARK_CAPTURE(BM_FaceEstimate, cnn, lrn::FaceMethod::Cnn);

// The stronger method's network (random weights: the cost does not depend
// on them) beside OpenCV's DNN module running the same layers.
rapport::perception::learning::Cnn face_net(int hw) {
  auto n = rapport::perception::learning::Cnn::assemble(
      1, hw, hw, rapport::test::face_net_layers({8, 16, 32, 64}, hw, 64, 7, false, 1));
  if (!n) std::abort();
  return std::move(n.value());
}

void BM_Cnn_Rapport(benchmark::State& state) {
  const int hw = static_cast<int>(state.range(0));
  const auto net = face_net(hw);
  std::vector<float> in(static_cast<std::size_t>(hw * hw), 0.5f), out(7);
  rapport::realtime::AllocationScope scope;
  for (auto _ : state) {
    net.forward(in, out);
    benchmark::DoNotOptimize(out.data());
  }
  report_allocations(state, scope.count());
  state.counters["MACs"] = static_cast<double>(net.multiply_adds());
}

void BM_Cnn_OpenCvDnn(benchmark::State& state) {
  const int hw = static_cast<int>(state.range(0));
  const auto net = face_net(hw);
  cv::dnn::Net dnn = rapport::test::opencv_net(net);
  std::vector<float> in(static_cast<std::size_t>(hw * hw), 0.5f);
  const int shape[] = {1, 1, hw, hw};
  const cv::Mat blob(4, shape, CV_32F, in.data());
  dnn.setInput(blob);
  dnn.forward();  // the first pass allocates the layers' buffers
  rapport::realtime::AllocationScope scope;
  for (auto _ : state) {
    dnn.setInput(blob);
    benchmark::DoNotOptimize(dnn.forward());
  }
  report_allocations(state, scope.count());
}

BENCHMARK(BM_Cnn_Rapport)->Arg(32)->Arg(40);
BENCHMARK(BM_Cnn_OpenCvDnn)->Arg(32)->Arg(40);

BENCHMARK_CAPTURE(BM_Classifier_Rapport, smile, "smile");
BENCHMARK_CAPTURE(BM_Classifier_Libsvm, smile, "smile");
BENCHMARK_CAPTURE(BM_Classifier_Rapport, pose, "pose");
BENCHMARK_CAPTURE(BM_Classifier_Libsvm, pose, "pose");

}  // namespace

BENCHMARK_MAIN();
