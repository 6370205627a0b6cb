// Time per frame of StereoConfig::Matcher::Sad against cv::StereoBM with the
// same parameters, on the same grey synthetic frames, with heap allocations
// per frame as a counter (all threads: StereoBM's workers allocate too).
//
// BM_StereoBM calls cv::StereoBM::compute directly (left reference, CV_16S
// out: the peer at its cheapest); BM_Sad goes through StereoMatcher with the
// daemon's right reference and includes the disparity/depth conversion.
// threads = 1 is the daemon's case (one pinned pipeline thread); 0 leaves
// OpenCV its default pool, for the record. On a shared machine run with
// --benchmark_repetitions=N: the "min" row is the least disturbed run.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "rapport/perception/stereo/stereo.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "synthetic_pair.hpp"

namespace {

using namespace rapport;
using namespace rapport::perception;

struct GreyPair {
  cv::Mat left, right;
  hal::StereoCalibration calib;
};

const GreyPair& grey_pair(int width) {
  static GreyPair pairs[2];
  GreyPair& p = pairs[width == 320 ? 0 : 1];
  if (p.left.empty()) {
    test::SyntheticPair s;
    if (const std::string err = test::render_default_pair(width, s); !err.empty()) {
      std::fprintf(stderr, "%s\n", err.c_str());
      std::abort();
    }
    cv::cvtColor(s.frame.left, p.left, cv::COLOR_BGR2GRAY);
    cv::cvtColor(s.frame.right, p.right, cv::COLOR_BGR2GRAY);
    p.calib = s.calib;
  }
  return p;
}

void report(benchmark::State& state, std::uint64_t allocations) {
  state.counters["allocs/frame"] = static_cast<double>(allocations) / static_cast<double>(state.iterations());
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Sad(benchmark::State& state) {
  const GreyPair& p = grey_pair(static_cast<int>(state.range(0)));
  StereoConfig c;
  c.matcher = StereoConfig::Matcher::Sad;
  StereoMatcher sm;
  if (!sm.init(c, p.calib, Reference::Right)) {
    state.SkipWithError("init failed");
    return;
  }
  const std::uint64_t before = realtime::total_allocations();
  for (auto _ : state) {
    benchmark::DoNotOptimize(sm.compute(p.left, p.right));
    benchmark::ClobberMemory();
  }
  report(state, realtime::total_allocations() - before);
  state.counters["density"] = sm.density();
}

void BM_StereoBM(benchmark::State& state) {
  const GreyPair& p = grey_pair(static_cast<int>(state.range(0)));
  const int threads_before = cv::getNumThreads();
  if (state.range(1) > 0) cv::setNumThreads(static_cast<int>(state.range(1)));
  const StereoConfig c;  // the parameters StereoMatcher gives cv::StereoBM
  auto bm = cv::StereoBM::create(c.num_disparities, c.block_size);
  bm->setPreFilterCap(c.prefilter_cap);
  bm->setTextureThreshold(c.texture_threshold);
  bm->setUniquenessRatio(c.uniqueness_ratio);
  bm->setSpeckleWindowSize(c.speckle_window);
  bm->setSpeckleRange(c.speckle_range);
  bm->setDisp12MaxDiff(c.disp12_max_diff);
  bm->setMinDisparity(c.min_disparity);
  cv::Mat disp16;
  bm->compute(p.left, p.right, disp16);  // sizes the output once
  const std::uint64_t before = realtime::total_allocations();
  for (auto _ : state) {
    bm->compute(p.left, p.right, disp16);
    benchmark::ClobberMemory();
  }
  report(state, realtime::total_allocations() - before);
  cv::setNumThreads(threads_before);
}

double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

BENCHMARK(BM_Sad)
    ->ArgName("width")
    ->Arg(320)
    ->Arg(640)
    ->ComputeStatistics("min", min_of)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_StereoBM)
    ->ArgNames({"width", "threads"})
    ->Args({320, 1})
    ->Args({640, 1})
    ->Args({320, 0})
    ->Args({640, 0})
    ->ComputeStatistics("min", min_of)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
