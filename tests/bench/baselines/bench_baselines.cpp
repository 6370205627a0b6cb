// One target's update per frame, for each baseline tracker and for the FLPF
// (without detections after the start, as the baselines), on the same 60
// frames of one person walking sideways at 2 m, 320x240. The shared per-frame
// work is outside the timing for every tracker: the HSV bin image (Nummiaro,
// FLPF; one HsvQuantiser pass serves every tracker, see bench_colour) and the
// depth and foreground (FLPF; the detection stage makes them). CamShift's own
// BGR->HSV conversion is inside, as it is its own.
//
// Counters: allocs/iter (heap allocations per update, malloc included outside
// sanitizer builds) and err_px (RMS head error over the timed updates).
// OpenCV runs single-threaded here (see walk()).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>

#include <benchmark/benchmark.h>

#include "baseline_frames.hpp"
#include "rapport/perception/baselines/baseline_tracker.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"
#include "rapport/perception/people/person_tests.hpp"
#include "rapport/perception/tracking/flpf.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace {

using namespace rapport;
using namespace rapport::perception;

constexpr int kFrames = 60;

const test::BaselineSequence& walk() {
  static const test::BaselineSequence s = [] {
    // One thread per target, as the pipeline runs its trackers: CSRT and
    // KCF would otherwise spread over OpenCV's pool, and their wall time
    // would measure the machine's load rather than their work.
    cv::setNumThreads(1);
    test::BaselineSequence seq = test::render_baseline_sequence(test::kSideways, kFrames, true);
    if (!seq.error.empty()) {
      std::fprintf(stderr, "sequence: %s\n", seq.error.c_str());
      std::abort();
    }
    return seq;
  }();
  return s;
}

// Runs `update(i)` for frames 1, 2, ... and restarts (untimed) at the end of
// the sequence, so every timed update is a tracking frame.
template <typename Start, typename Update>
void run(benchmark::State& state, Start start, Update update) {
  const test::BaselineSequence& s = walk();
  if (!start()) return state.SkipWithError("start failed");
  std::size_t i = 1;
  double se = 0;
  std::uint64_t allocations = 0;
  for (auto _ : state) {
    const std::uint64_t before = realtime::thread_allocations();
    const cv::Point2f head = update(i);
    allocations += realtime::thread_allocations() - before;
    const cv::Point2f d = head - s.frames[i].person.head_px;
    se += static_cast<double>(d.dot(d));
    if (++i == s.frames.size()) {
      state.PauseTiming();
      if (!start()) return state.SkipWithError("restart failed");
      i = 1;
      state.ResumeTiming();
    }
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["allocs/iter"] = static_cast<double>(allocations) / n;
  state.counters["err_px"] = std::sqrt(se / n);
}

void BM_Baseline(benchmark::State& state, const char* kind) {
  const test::BaselineSequence& s = walk();
  auto made = make_baseline_tracker(kind, {});
  if (!made) return state.SkipWithError(made.message().c_str());
  std::unique_ptr<BaselineTracker> t = std::move(made).value();
  const hal::PersonTruth& p = s.frames[0].person;
  run(
      state, [&] { return static_cast<bool>(t->start(s.inputs(0), p.face_rect, p.head_px)); },
      [&](std::size_t i) { return t->update(s.inputs(i)).head_px; });
}

// The FLPF as the pipeline runs it for one person: 50 particles weighted by
// FSRI, FSFI -> FSC, FSPPDI, FSTI, no detections (no short-cut).
void BM_Flpf(benchmark::State& state) {
  const test::BaselineSequence& s = walk();
  auto rules = load_flpf_rule_bases(RAPPORT_SOURCE_DIR "/config/fuzzy");
  if (!rules) return state.SkipWithError(rules.message().c_str());
  auto flpf = std::make_unique<FlpfTracker>();
  if (Status st = flpf->init({}, s.calib, std::move(rules.value())); !st)
    return state.SkipWithError(st.message().c_str());
  auto track = std::make_unique<Track>();
  auto inputs = [&](std::size_t i) {
    FrameInputs in{};
    in.bins = &s.frames[i].bins;
    in.depth = &s.frames[i].depth;
    in.foreground = &s.frames[i].foreground;
    return in;
  };
  run(
      state,
      [&] {
        const cv::Rect face = s.frames[0].person.face_rect;
        *track = Track{};
        track->id = 1;
        track->label = 1;
        flpf->start(*track, face, face_depth(face, s.frames[0].depth), inputs(0));
        return track->active;
      },
      [&](std::size_t i) {
        (void)flpf->step(*track, inputs(i), {});
        return track->head_px;
      });
}

}  // namespace

BENCHMARK(BM_Flpf)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Baseline, nummiaro, "nummiaro")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Baseline, camshift, "camshift")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Baseline, csrt, "csrt")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Baseline, kcf, "kcf")->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
