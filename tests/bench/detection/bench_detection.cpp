// The detection stage per frame (issue 4's cost target: p99 <= 15 ms at
// 320x240 on one core) beside its peer, the plain OpenCV way of doing the
// same steps: cv::StereoBM, cv::BackgroundSubtractorMOG2 and
// cv::CascadeClassifier::detectMultiScale over the whole frame.
//
// Frames are rendered before timing (the renderer is not measured) from the
// built-in default scenario, or from RAPPORT_BENCH_SCENARIO (a TOML file),
// rendered at 320x240 and at 640x480. The background is learnt first. p50 and
// p99 are over every frame timed; one thread. Ours runs twice: with the face
// search unbounded (the library's default) and with the daemon's default
// window budget ([detection] max_windows), which is what rapportd runs.
#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <opencv2/video/background_segm.hpp>

#include "rapport/daemon/config.hpp"
#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/perception/detection/people_detector.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace {

using namespace rapport;
namespace syn = rapport::drivers::synthetic;
namespace perc = rapport::perception;

constexpr int kLearn = 30, kTimed = 150;

struct Clip {
  hal::StereoCalibration calib;
  double camera_height = 1.2;
  std::vector<cv::Mat> left, right;
};

const Clip& clip(int width) {
  static Clip clips[2];
  Clip& c = clips[width > 320 ? 1 : 0];
  if (!c.left.empty()) return c;
  const char* path = std::getenv("RAPPORT_BENCH_SCENARIO");
  auto sc = path ? syn::load_scenario(path) : syn::default_scenario();
  if (!sc) std::abort();
  syn::Scenario s = sc.value();
  s.camera.width = width;
  s.camera.height = width * 3 / 4;
  s.camera.focal_px = 0;  // 400 px at 320: the same field of view
  syn::SyntheticOptions o;
  o.pacing = syn::Pacing::AsFastAsPossible;
  syn::SyntheticSource src(s, o);
  if (!src.open()) std::abort();
  c.calib = src.calibration();
  c.camera_height = s.camera.height_m;
  hal::StereoFrame f;
  f.allocate(c.calib.image_size, true);
  for (int i = 0; i < kLearn + kTimed; ++i) {
    if (src.render(static_cast<std::uint64_t>(i), f) != hal::GrabStatus::Ok) std::abort();
    c.left.push_back(f.left.clone());
    c.right.push_back(f.right.clone());
  }
  return c;
}

void report(benchmark::State& state, std::vector<double>& ms, double allocs) {
  std::sort(ms.begin(), ms.end());
  if (ms.empty()) return;
  state.counters["p50_ms"] = ms[ms.size() / 2];
  state.counters["p99_ms"] =
      ms[std::min(ms.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(ms.size())))];
  state.counters["max_ms"] = ms.back();
  state.counters["allocs_per_frame"] = allocs;
}

double since_ms(std::int64_t t0) {
  return static_cast<double>(cv::getTickCount() - t0) * 1000.0 / cv::getTickFrequency();
}

void BM_RapportDetection(benchmark::State& state) {
  const Clip& c = clip(static_cast<int>(state.range(0)));
  perc::DetectionConfig cfg;
  if (state.range(1) != 0) cfg = daemon::DetectionSettings{}.perception;
  cfg.faces.camera_height_m = static_cast<float>(c.camera_height);
  auto f1 = fuzzy::load_fcl(RAPPORT_SOURCE_DIR "/config/fuzzy/FST1.fcl");
  auto f2 = fuzzy::load_fcl(RAPPORT_SOURCE_DIR "/config/fuzzy/FST2.fcl");
  perc::PeopleDetector det;
  if (!f1 || !f2 || !det.init(cfg, c.calib, std::move(f1.value()), std::move(f2.value()))) {
    state.SkipWithError("init failed");
    return;
  }
  for (int i = 0; i < kLearn; ++i) {
    (void)det.prepare(c.left[static_cast<std::size_t>(i)], c.right[static_cast<std::size_t>(i)]);
    (void)det.detect();
  }
  std::vector<double> ms;
  ms.reserve(100000);
  std::size_t i = kLearn;
  std::uint64_t allocs = 0, frames = 0;
  int accepted = 0;
  for (auto _ : state) {
    const auto a0 = realtime::thread_allocations();
    const std::int64_t t0 = cv::getTickCount();
    (void)det.prepare(c.left[i], c.right[i]);
    accepted += det.detect().accepted;
    ms.push_back(since_ms(t0));
    allocs += realtime::thread_allocations() - a0;
    ++frames;
    if (++i == c.left.size()) i = kLearn;
  }
  report(state, ms, static_cast<double>(allocs) / static_cast<double>(frames));
  state.counters["accepted_per_frame"] = static_cast<double>(accepted) / static_cast<double>(frames);
  state.counters["max_windows"] = cfg.faces.max_windows;
}

// The same steps the straightforward OpenCV way: whole-frame search, no
// depth or foreground gating, no FST tests (cheaper than ours there).
void BM_OpenCvSteps(benchmark::State& state) {
  const Clip& c = clip(static_cast<int>(state.range(0)));
  cv::setNumThreads(0);  // one core, as the pipeline thread has
  auto bm = cv::StereoBM::create(64, 9);
  auto mog = cv::createBackgroundSubtractorMOG2(500, 16, false);
  cv::CascadeClassifier cascade("/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml");
  if (cascade.empty()) {
    state.SkipWithError("no cascade");
    return;
  }
  const int min_face = static_cast<int>(0.196 * c.calib.fx / 5.0);
  cv::Mat gl, gr, disp, fg;
  std::vector<cv::Rect> faces;
  for (int i = 0; i < kLearn; ++i) mog->apply(c.right[static_cast<std::size_t>(i)], fg);
  std::vector<double> ms;
  ms.reserve(100000);
  std::size_t i = kLearn;
  std::uint64_t allocs = 0, frames = 0;
  for (auto _ : state) {
    const auto a0 = realtime::thread_allocations();
    const std::int64_t t0 = cv::getTickCount();
    cv::cvtColor(c.left[i], gl, cv::COLOR_BGR2GRAY);
    cv::cvtColor(c.right[i], gr, cv::COLOR_BGR2GRAY);
    bm->compute(gl, gr, disp);
    mog->apply(c.right[i], fg);
    cascade.detectMultiScale(gr, faces, 1.1, 3, 0, {std::max(min_face, 1), std::max(min_face, 1)});
    benchmark::DoNotOptimize(faces.data());
    ms.push_back(since_ms(t0));
    allocs += realtime::thread_allocations() - a0;
    ++frames;
    if (++i == c.left.size()) i = kLearn;
  }
  report(state, ms, static_cast<double>(allocs) / static_cast<double>(frames));
}

}  // namespace

BENCHMARK(BM_RapportDetection)
    ->ArgsProduct({{320, 640}, {0, 1}})
    ->ArgNames({"width", "daemon_budget"})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);
BENCHMARK(BM_OpenCvSteps)->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK_MAIN();
