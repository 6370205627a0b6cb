// The Bumblebee2 frame conversion on the camera thread (deinterleave,
// demosaic, halve), and our 2x2 area average beside its peer cv::resize
// (INTER_AREA), which gives the same pixels but allocates a buffer per call.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "rapport/drivers/camera/dc1394/raw_stereo.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace {

using rapport::drivers::BayerTile;
using rapport::drivers::Demosaic;

cv::Mat noise(cv::Size size, int type) {
  cv::Mat m(size, type);
  cv::randu(m, 0, 256);
  return m;
}

void report_allocations(benchmark::State& state, std::uint64_t before) {
  state.counters["allocs/iter"] = benchmark::Counter(
      static_cast<double>(rapport::realtime::thread_allocations() - before), benchmark::Counter::kAvgIterations);
}

void BM_HalveRapport(benchmark::State& state) {
  cv::setNumThreads(0);
  const cv::Mat src = noise({640, 480}, CV_8UC3);
  cv::Mat dst(240, 320, CV_8UC3);
  const std::uint64_t before = rapport::realtime::thread_allocations();
  for (auto _ : state) {
    rapport::drivers::halve_area(src, dst);
    benchmark::DoNotOptimize(dst.data);
  }
  report_allocations(state, before);
}
BENCHMARK(BM_HalveRapport)->Unit(benchmark::kMicrosecond);

void BM_HalveOpenCvResizeArea(benchmark::State& state) {
  cv::setNumThreads(0);
  const cv::Mat src = noise({640, 480}, CV_8UC3);
  cv::Mat dst(240, 320, CV_8UC3);
  const std::uint64_t before = rapport::realtime::thread_allocations();
  for (auto _ : state) {
    cv::resize(src, dst, dst.size(), 0, 0, cv::INTER_AREA);
    benchmark::DoNotOptimize(dst.data);
  }
  report_allocations(state, before);
}
BENCHMARK(BM_HalveOpenCvResizeArea)->Unit(benchmark::kMicrosecond);

// One grab's conversion of a Format7 mode 3 frame; args: sensor width,
// height, frames halved (1) or not (0), demosaic (0 bilinear, 1 edge-aware).
void BM_Bumblebee2Frame(benchmark::State& state) {
  cv::setNumThreads(0);
  const cv::Size sensor(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const cv::Size out = state.range(2) != 0 ? cv::Size(sensor.width / 2, sensor.height / 2) : sensor;
  const cv::Mat raw16 = noise(sensor, CV_8UC2);
  rapport::drivers::RawStereo conv;
  if (!conv.init(sensor, out, BayerTile::RGGB, static_cast<Demosaic>(state.range(3)))) {
    state.SkipWithError("init");
    return;
  }
  cv::Mat left(out, CV_8UC3), right(out, CV_8UC3);
  conv.convert_interleaved(raw16.data, raw16.step, 1, left, right);  // warm-up
  const std::uint64_t before = rapport::realtime::thread_allocations();
  for (auto _ : state) {
    conv.convert_interleaved(raw16.data, raw16.step, 1, left, right);
    benchmark::DoNotOptimize(left.data);
  }
  report_allocations(state, before);
  state.SetLabel(std::string(rapport::drivers::to_string(static_cast<Demosaic>(state.range(3)))) + " -> " +
                 std::to_string(out.width) + "x" + std::to_string(out.height));
}
BENCHMARK(BM_Bumblebee2Frame)
    ->Args({640, 480, 1, 0})
    ->Args({640, 480, 1, 1})
    ->Args({640, 480, 0, 0})
    ->Args({1024, 768, 1, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
