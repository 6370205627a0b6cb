// The probabilistic tracker (thesis Sec. 3.1) beside its peer, the FLPF
// (Sec. 3.2.1), on one synthetic 320x240 frame with a person at 2 m in front
// of another at 3.2 m, 50 particles each, with heap allocations per
// iteration: begin_frame() (the shared Sobel pass, once per frame) and one
// track's step() (the thesis: ~10 ms per Condensation iteration, 22.6 ms per
// FLPF tracker).
#include <cstdio>
#include <cstdlib>
#include <string>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "rapport/perception/fuzzy/fcl.hpp"
#include "rapport/perception/people/person_tests.hpp"
#include "rapport/perception/tracking/condensation.hpp"
#include "rapport/perception/tracking/flpf.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "tracking_frames.hpp"

namespace {

using namespace rapport;
using namespace rapport::perception;

const char* kScene = R"([scenario]
loop = false
duration_s = 1.0
[[person]]
id = 1
shirt_color = [190, 40, 40]
path = [[0.0, 0.0, 2.0]]
[[person]]
id = 2
shirt_color = [40, 150, 70]
path = [[0.0, 0.45, 3.2]]
)";

struct Scene {
  test::TrackingFrame w;
  HsvQuantiser q;
  cv::Mat gray;
  FrameInputs in;
  cv::Rect face;
  float face_z = 0.f;
};

const Scene& scene() {
  static Scene s;
  if (!s.gray.empty()) return s;
  s.w = test::render_tracking_frame(kScene, 320);
  if (!s.w.error.empty() || !s.q.init(s.w.calib.image_size, HsvBins{}) || !s.q.quantise(s.w.frame.right)) {
    std::fprintf(stderr, "scene setup failed: %s\n", s.w.error.c_str());
    std::abort();
  }
  cv::cvtColor(s.w.frame.right, s.gray, cv::COLOR_BGR2GRAY);
  s.in.bins = &s.q.bins();
  s.in.gray = &s.gray;
  s.in.depth = &s.w.frame.truth.depth_m;
  s.in.foreground = &s.w.foreground;
  s.face = s.w.frame.truth.people[0].face_rect;
  s.face_z = face_depth(s.face, s.w.frame.truth.depth_m);
  return s;
}

void report(benchmark::State& state, std::uint64_t allocations) {
  state.counters["allocs/iter"] = static_cast<double>(allocations) / static_cast<double>(state.iterations());
}

void BM_Condensation_BeginFrame(benchmark::State& state) {
  const Scene& s = scene();
  CondensationTracker t;
  if (!t.init({}, s.w.calib)) return state.SkipWithError("init");
  const std::uint64_t before = realtime::thread_allocations();
  for (auto _ : state) {
    t.begin_frame(s.in);
    benchmark::ClobberMemory();
  }
  report(state, realtime::thread_allocations() - before);
}

void BM_Condensation_Step(benchmark::State& state) {
  const Scene& s = scene();
  CondensationConfig cfg;
  cfg.particles = static_cast<int>(state.range(0));
  CondensationTracker t;
  if (!t.init(cfg, s.w.calib)) return state.SkipWithError("init");
  Track track;
  track.id = track.label = 1;
  t.begin_frame(s.in);
  t.start(track, s.face, s.face_z, s.in);
  if (!track.active) return state.SkipWithError("start");
  int evaluated = 0;
  const std::uint64_t before = realtime::thread_allocations();
  for (auto _ : state) {
    const StepResult r = t.step(track, s.in, {});
    evaluated += r.evaluated;
    benchmark::DoNotOptimize(track.head_px);
  }
  report(state, realtime::thread_allocations() - before);
  state.counters["particles/iter"] = static_cast<double>(evaluated) / static_cast<double>(state.iterations());
}

void BM_Flpf_Step(benchmark::State& state) {
  const Scene& s = scene();
  auto load = [](const char* name) {
    auto e = fuzzy::load_fcl(std::string(RAPPORT_SOURCE_DIR "/config/fuzzy/") + name + ".fcl");
    if (!e) {
      std::fprintf(stderr, "%s\n", e.message().c_str());
      std::abort();
    }
    return std::move(e).value();
  };
  FlpfConfig cfg;
  cfg.particles = static_cast<int>(state.range(0));
  FlpfTracker t;
  if (!t.init(cfg, s.w.calib, {load("FSRI"), load("FSFI"), load("FSC"), load("FSPPDI"), load("FSTI")}))
    return state.SkipWithError("init");
  Track track;
  track.id = track.label = 1;
  t.start(track, s.face, s.face_z, s.in);
  if (!track.active) return state.SkipWithError("start");
  const std::uint64_t before = realtime::thread_allocations();
  for (auto _ : state) {
    benchmark::DoNotOptimize(t.step(track, s.in, {}));
    benchmark::DoNotOptimize(track.head_px);
  }
  report(state, realtime::thread_allocations() - before);
}

BENCHMARK(BM_Condensation_BeginFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Condensation_Step)->ArgName("particles")->Arg(50)->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Flpf_Step)->ArgName("particles")->Arg(50)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
