// BackgroundModel::apply vs cv::BackgroundSubtractorMOG2::apply on the same
// synthetic frames (two people in the default room), both after learning.
// Ours gets StereoBM depth (its real input, NaN where unmatched) or none.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/video/background_segm.hpp>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/perception/background/background.hpp"
#include "rapport/perception/stereo/stereo.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace {

using namespace rapport;
using namespace rapport::drivers::synthetic;

constexpr int kLearn = 30, kFrames = 8;

struct Frames {
  std::vector<cv::Mat> learn_bgr, learn_depth, bgr, depth;
};

Scenario make_scenario(int width, bool people) {
  std::string toml(default_scenario_toml());
  toml = toml.substr(0, toml.find("[[person]]"));
  if (people)
    toml += "[[person]]\nshirt_color = [205, 190, 170]\npath = [[0.0, -0.6, 2.5], [4.0, 0.4, 2.5]]\n"
            "[[person]]\nshirt_color = [160, 60, 50]\npath = [[0.0, 1.0, 4.0], [4.0, -1.0, 4.0]]\n"
            "left_arm = [[0.0, \"waving\"]]\n";
  auto sc = parse_scenario(toml, "bench_background", ".");
  if (!sc) {
    std::fprintf(stderr, "%s\n", sc.message().c_str());
    std::abort();
  }
  Scenario s = sc.value();
  s.lighting.gain.clear();
  s.camera.width = width;
  s.camera.height = width * 3 / 4;
  s.camera.focal_px = 400.0 * width / 320.0;  // the same view at both sizes
  return s;
}

// Learning frames of the empty room, then frames with people; depth from the
// stereo matcher the pipeline uses.
const Frames& frames(int width) {
  static Frames f320, f640;
  Frames& f = width == 320 ? f320 : f640;
  if (!f.bgr.empty()) return f;
  for (bool people : {false, true}) {
    SyntheticSource src(make_scenario(width, people), {Pacing::AsFastAsPossible, {}, 0});
    perception::StereoMatcher sm;
    if (!src.open() || !sm.init(perception::StereoConfig{}, src.calibration())) std::abort();
    hal::StereoFrame s;
    for (int i = 0; i < (people ? kFrames : kLearn); ++i) {
      if (src.render(static_cast<std::uint64_t>(people ? 7 * i : i), s) != hal::GrabStatus::Ok ||
          !sm.compute(s.left, s.right))
        std::abort();
      (people ? f.bgr : f.learn_bgr).push_back(s.right.clone());
      (people ? f.depth : f.learn_depth).push_back(sm.depth().clone());
    }
  }
  return f;
}

void allocations_counter(benchmark::State& state, std::uint64_t before) {
  state.counters["allocs/iter"] = static_cast<double>(realtime::thread_allocations() - before) /
                                  static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
}

void BM_BackgroundModel(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const bool with_depth = state.range(1) != 0;
  const Frames& f = frames(width);
  perception::BackgroundModel model;
  if (!model.init(perception::BackgroundConfig{}, f.bgr[0].size())) {
    state.SkipWithError("init failed");
    return;
  }
  const cv::Mat none;
  for (int i = 0; i < kLearn; ++i)
    if (!model.apply(f.learn_bgr[static_cast<std::size_t>(i)],
                     with_depth ? f.learn_depth[static_cast<std::size_t>(i)] : none))
      std::abort();
  std::size_t i = 0;
  const auto before = realtime::thread_allocations();
  for (auto _ : state) {
    const std::size_t k = i++ % kFrames;
    benchmark::DoNotOptimize(model.apply(f.bgr[k], with_depth ? f.depth[k] : none));
  }
  allocations_counter(state, before);
  state.counters["fg%"] = 100 * model.foreground_fraction();
}
BENCHMARK(BM_BackgroundModel)
    ->ArgNames({"width", "depth"})
    ->Args({320, 1})
    ->Args({320, 0})
    ->Args({640, 1})
    ->Args({640, 0})
    ->Unit(benchmark::kMillisecond);

void BM_MOG2(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const Frames& f = frames(width);
  // Single-threaded like ours (and like the pipeline's perception thread).
  const int threads = cv::getNumThreads();
  cv::setNumThreads(static_cast<int>(state.range(1)));
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog = cv::createBackgroundSubtractorMOG2();
  cv::Mat mask;
  for (const cv::Mat& m : f.learn_bgr) mog->apply(m, mask);
  std::size_t i = 0;
  const auto before = realtime::thread_allocations();
  for (auto _ : state) {
    mog->apply(f.bgr[i++ % kFrames], mask);
    benchmark::DoNotOptimize(mask.data);
  }
  allocations_counter(state, before);
  cv::setNumThreads(threads);
}
BENCHMARK(BM_MOG2)
    ->ArgNames({"width", "threads"})
    ->Args({320, 1})
    ->Args({320, 0})
    ->Args({640, 1})
    ->Args({640, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
