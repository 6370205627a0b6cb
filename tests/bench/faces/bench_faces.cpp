// Face detection per frame beside its peer, cv::CascadeClassifier::
// detectMultiScale (scale 1.1, minNeighbors 3, minSize of a face at 5 m), on
// the same synthetic frames: ours with the gates off, with the depth gate
// (truth depth; with and without the upscaled far-face search) and with depth
// plus a foreground mask (truth people vs the empty room, i.e. a perfect
// background model). One thread: the budget is one core.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/perception/faces/face_detector.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace {

using namespace rapport;
using namespace rapport::perception;
using namespace rapport::drivers::synthetic;

struct Frame {
  cv::Mat gray, depth, fg;
};

struct Frames {
  double focal = 0;
  std::vector<Frame> frames;
};

Scenario scenario(int width, bool people) {
  std::string toml(default_scenario_toml());
  if (!people) toml = toml.substr(0, toml.find("[[person]]"));
  auto sc = parse_scenario(toml, "bench", ".");
  if (!sc) {
    std::fprintf(stderr, "%s\n", sc.message().c_str());
    std::abort();
  }
  Scenario s = sc.value();
  s.camera.width = width;
  s.camera.height = width * 3 / 4;
  s.camera.focal_px = 0;  // 400 * width / 320
  return s;
}

// Eight frames across the default scenario's 40 s loop: person 1 walks from
// 4.5 m to 1.5 m and back, person 2 crosses at 3.2 m.
const Frames& frames(int width) {
  static std::vector<std::pair<int, Frames>> cache;
  for (const auto& [w, f] : cache)
    if (w == width) return f;
  SyntheticSource room(scenario(width, false), {Pacing::AsFastAsPossible, {}, 0});
  SyntheticSource world(scenario(width, true), {Pacing::AsFastAsPossible, {}, 0});
  if (!room.open() || !world.open()) std::abort();
  Frames out;
  out.focal = world.calibration().fx;
  hal::StereoFrame empty, f;
  for (int i = 0; i < 8; ++i) {
    const std::uint64_t index = static_cast<std::uint64_t>(i) * 75 + 30;
    if (world.render(index, f) != hal::GrabStatus::Ok || room.render(index, empty) != hal::GrabStatus::Ok) std::abort();
    Frame fr;
    cv::cvtColor(f.right, fr.gray, cv::COLOR_BGR2GRAY);
    fr.depth = f.truth.depth_m.clone();
    cv::Mat diff;
    cv::absdiff(f.truth.depth_m, empty.truth.depth_m, diff);
    fr.fg = diff > 0.05;
    out.frames.push_back(fr);
  }
  cache.emplace_back(width, std::move(out));
  return cache.back().second;
}

void counters(benchmark::State& state, std::uint64_t allocs, double windows, double faces) {
  const auto n = static_cast<double>(state.iterations());
  state.counters["allocs/iter"] = static_cast<double>(allocs) / n;
  if (windows >= 0) state.counters["windows"] = windows / n;
  state.counters["faces"] = faces / n;
}

void BM_OpenCVDetectMultiScale(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const Frames& fs = frames(width);
  cv::CascadeClassifier cc(FaceDetectorConfig{}.cascade_path);
  if (cc.empty()) {
    state.SkipWithError("no cascade");
    return;
  }
  // minSize: the smallest window a face at max_distance_m can have within the
  // width tolerance -- the smallest our native levels search, so both search
  // the same windows when ours is ungated.
  const FaceDetectorConfig cfg;
  const auto fw = static_cast<double>(cfg.face_width_m), tol = static_cast<double>(cfg.width_tolerance),
             zmax = static_cast<double>(cfg.max_distance_m);
  const int min_size = cvRound(fw * (1.0 - tol) * fs.focal / zmax);
  std::vector<cv::Rect> out;
  double faces = 0;
  std::size_t i = 0;
  const auto before = realtime::thread_allocations();
  for (auto _ : state) {
    cc.detectMultiScale(fs.frames[i++ % fs.frames.size()].gray, out, 1.1, 3, 0, cv::Size(min_size, min_size));
    faces += static_cast<double>(out.size());
  }
  counters(state, realtime::thread_allocations() - before, -1, faces);
}

enum Mode { kUngated, kGated, kGatedNoUpscale, kGatedForeground };

void BM_Ours(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const auto mode = static_cast<Mode>(state.range(1));
  const Frames& fs = frames(width);
  FaceDetectorConfig cfg;
  cfg.upscale_small_faces = mode != kGatedNoUpscale;
  FaceDetector det;
  if (Status s = det.init(cfg, fs.frames[0].gray.size(), fs.focal); !s) {
    state.SkipWithError(s.message().c_str());
    return;
  }
  const cv::Mat none;
  auto run = [&](const Frame& f) {
    return det.detect(f.gray, mode == kUngated ? none : f.depth, mode == kGatedForeground ? f.fg : none);
  };
  for (const Frame& f : fs.frames) (void)run(f);  // warm-up: the first call may not allocate either, but counts
  double windows = 0, faces = 0;
  std::size_t i = 0;
  const auto before = realtime::thread_allocations();
  for (auto _ : state) {
    faces += static_cast<double>(run(fs.frames[i++ % fs.frames.size()]).size());
    windows += static_cast<double>(det.stats().windows_evaluated);
  }
  counters(state, realtime::thread_allocations() - before, windows, faces);
}

const char* const kModes[] = {"ungated", "depth_gated", "depth_gated_no_upscale", "depth_fg_gated"};

void args(benchmark::internal::Benchmark* b) {
  for (int w : {320, 640})
    for (int m = kUngated; m <= kGatedForeground; ++m) b->Args({w, m});
}

}  // namespace

BENCHMARK(BM_OpenCVDetectMultiScale)->ArgName("width")->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Ours)->ArgNames({"width", "mode"})->Apply(args)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  std::printf("modes: 0 = %s, 1 = %s, 2 = %s, 3 = %s\n", kModes[0], kModes[1], kModes[2], kModes[3]);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
