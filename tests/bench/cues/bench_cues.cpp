// The Cues stage and the whole frame (issue 14's cost target: the cues and
// scores of 4 people <= 3 ms p99 in the Cues stage, the whole frame with
// them <= 20 ms p99 at 320x240 on one core), per frame, as rapportd runs
// them: PeopleFrame with the production cue table on every frame of a
// group scenario. The peer is the thesis: 22.6 ms per tracker alone.
//
// Frames are rendered before timing, from tests/scenarios/cue_group_four.toml
// (GENKI faces: it needs ../shared) or RAPPORT_BENCH_SCENARIO. p50 and p99
// are over the frames with at least one person; `people` is how many the
// tracker reported per such frame, `cues_per_person` the Cues stage's time
// divided by them, and `allocs_per_frame` the heap allocations of the
// whole frame after the first pass.
#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "rapport/daemon/config.hpp"
#include "rapport/daemon/people_setup.hpp"
#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/perception/cues/cue_table.hpp"
#include "rapport/perception/frame/frame_budget.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace {

using namespace rapport;
namespace syn = rapport::drivers::synthetic;
namespace perc = rapport::perception;

struct Clip {
  syn::Scenario scenario;
  hal::StereoCalibration calib;
  std::vector<hal::StereoFrame> frames;
  std::string error;
};

const Clip& clip() {
  static Clip c;
  static bool done = false;
  if (done) return c;
  done = true;
  const char* env = std::getenv("RAPPORT_BENCH_SCENARIO");
  const std::string path = env ? env : RAPPORT_SOURCE_DIR "/tests/scenarios/cue_group_four.toml";
  auto sc = syn::load_scenario(path);
  if (!sc) {
    c.error = sc.message();
    return c;
  }
  c.scenario = sc.value();
  syn::SyntheticOptions o;
  o.pacing = syn::Pacing::AsFastAsPossible;
  syn::SyntheticSource src(c.scenario, o);
  if (Status s = src.open(); !s) {
    c.error = path + ": " + s.message();
    return c;
  }
  c.calib = src.calibration();
  c.frames.resize(static_cast<std::size_t>(c.scenario.frame_count()));
  for (std::size_t i = 0; i < c.frames.size(); ++i) {
    c.frames[i].allocate(c.calib.image_size, false);
    if (src.render(i, c.frames[i]) != hal::GrabStatus::Ok) {
      c.error = path + ": rendering failed";
      return c;
    }
  }
  return c;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void BM_CuesAndFrame(benchmark::State& state) {
  const Clip& c = clip();
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return;
  }
  daemon::Config cfg;
  cfg.detection.perception.faces.camera_height_m = static_cast<float>(c.scenario.camera.height_m);
  cfg.pipeline.budget.fps = c.scenario.fps;
  perc::PeopleFrame people;
  if (Status s = daemon::init_people(people, cfg, c.calib, perc::cues::cue_table()); !s) {
    state.SkipWithError(s.message().c_str());
    return;
  }
  perc::UnboundedBudget budget;
  std::vector<double> cues_ms, frame_ms, per_person_ms;
  double people_sum = 0;
  std::uint64_t allocs = 0, timed = 0;
  std::size_t pass = 0, i = 0;
  for (auto _ : state) {
    const hal::StereoFrame& f = c.frames[i];
    const std::uint64_t a0 = realtime::thread_allocations();
    const std::int64_t t0 = budget.now_ns();
    const perc::FrameResult& r = people.run(f, budget);
    const std::int64_t ns = budget.now_ns() - t0;
    benchmark::DoNotOptimize(r.people.count);
    if (pass > 0) {
      allocs += realtime::thread_allocations() - a0;
      ++timed;
    }
    if (r.people.count > 0) {
      cues_ms.push_back(static_cast<double>(budget.last_ns(perc::FrameBudget::Part::Cues)) / 1e6);
      frame_ms.push_back(static_cast<double>(ns) / 1e6);
      per_person_ms.push_back(cues_ms.back() / r.people.count);
      people_sum += r.people.count;
    }
    if (++i == c.frames.size()) {
      i = 0;
      ++pass;
    }
  }
  const double n = static_cast<double>(cues_ms.size());
  state.counters["people"] = n > 0 ? people_sum / n : 0.0;
  state.counters["cues_ms_p50"] = percentile(cues_ms, 0.5);
  state.counters["cues_ms_p99"] = percentile(cues_ms, 0.99);
  state.counters["cues_per_person_ms_p99"] = percentile(per_person_ms, 0.99);
  state.counters["frame_ms_p50"] = percentile(frame_ms, 0.5);
  state.counters["frame_ms_p99"] = percentile(frame_ms, 0.99);
  state.counters["allocs_per_frame"] = timed > 0 ? static_cast<double>(allocs) / static_cast<double>(timed) : 0.0;
  state.SetLabel("thesis: 22.6 ms per tracker");
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  // Two passes over the clip: the second shows the per-frame allocations.
  const auto frames = static_cast<benchmark::IterationCount>(std::max<std::size_t>(clip().frames.size(), 1));
  benchmark::RegisterBenchmark("BM_CuesAndFrame", BM_CuesAndFrame)
      ->Iterations(2 * frames)
      ->Unit(benchmark::kMillisecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
