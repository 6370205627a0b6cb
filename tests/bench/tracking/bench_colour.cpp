// The colour model's per-frame work beside its OpenCV peer, on the same
// synthetic frames at 320x240 and 640x480, with heap allocations per iteration:
//  * the bin image: HsvQuantiser::quantise vs cv::cvtColor(BGR2HSV) + binning;
//  * one particle's colour cue for a person at 2 m: head and torso histograms
//    (accumulate over EllipseSpans) + two Bhattacharyya coefficients, vs
//    cv::ellipse masks + cv::calcHist + cv::compareHist(HISTCMP_BHATTACHARYYA),
//    both with and without the occlusion/foreground masks.
#include <cstdio>
#include <cstdlib>
#include <string>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "rapport/perception/tracking/colour_model.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "tracking_frames.hpp"

namespace {

using namespace rapport;
using namespace rapport::perception;

// One person at 2 m (head 40x60 px, torso 80x120 px at 320x240) in front of
// another at 3.2 m, in the default room.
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
  PersonProjection near;
  cv::Mat labels;  // the farther person drawn as 2 where the nearer does not cover them
};

const Scene& scene(int width) {
  static Scene s320, s640;
  Scene& s = width == 320 ? s320 : s640;
  if (!s.w.frame.right.empty()) return s;
  s.w = test::render_tracking_frame(kScene, width);
  if (!s.w.error.empty() || !s.q.init(s.w.calib.image_size, HsvBins{}) || !s.q.quantise(s.w.frame.right)) {
    std::fprintf(stderr, "scene setup failed: %s\n", s.w.error.c_str());
    std::abort();
  }
  const auto& t = s.w.frame.truth.people;
  s.near = project_person(t[0].head_px, t[0].head_m[2], BodyModel{}, s.w.calib);
  const PersonProjection far = project_person(t[1].head_px, t[1].head_m[2], BodyModel{}, s.w.calib);
  s.labels = cv::Mat(s.w.calib.image_size, CV_8UC1, cv::Scalar(0));
  cv::ellipse(s.labels, far.torso.centre, far.torso.half_axes, 0, 0, 360, cv::Scalar(2), cv::FILLED);
  return s;
}

void report(benchmark::State& state, std::uint64_t allocations) {
  state.counters["allocs/iter"] = static_cast<double>(allocations) / static_cast<double>(state.iterations());
}

void BM_Quantise_Ours(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  HsvQuantiser q;
  if (!q.init(s.w.calib.image_size, HsvBins{})) return state.SkipWithError("init");
  const std::uint64_t before = realtime::thread_allocations();
  for (auto _ : state) {
    benchmark::DoNotOptimize(q.quantise(s.w.frame.right));
    benchmark::ClobberMemory();
  }
  report(state, realtime::thread_allocations() - before);
}

void BM_Quantise_OpenCV(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  const HsvBinning& binning = s.q.binning();
  cv::Mat hsv, out(s.w.calib.image_size, CV_8UC1);
  const std::uint64_t before = realtime::thread_allocations();
  for (auto _ : state) {
    cv::cvtColor(s.w.frame.right, hsv, cv::COLOR_BGR2HSV);
    for (int y = 0; y < hsv.rows; ++y) {
      const std::uint8_t* p = hsv.ptr<std::uint8_t>(y);
      std::uint8_t* o = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < hsv.cols; ++x, p += 3) o[x] = static_cast<std::uint8_t>(binning.from_hsv(p[0], p[1], p[2]));
    }
    benchmark::ClobberMemory();
  }
  report(state, realtime::thread_allocations() - before);
}

// range(1): 0 = ellipse only, 1 = also occlusion labels (self = 1) and foreground.
void BM_ParticleColour_Ours(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  const bool masks = state.range(1) != 0;
  const int n = s.q.binning().bins().size();
  ColourHistogram model_h(n), model_t(n), head(n), torso(n);
  accumulate(model_h, s.q.bins(), s.near.head, nullptr, 0, nullptr);
  accumulate(model_t, s.q.bins(), s.near.torso, nullptr, 0, nullptr);
  const cv::Mat* L = masks ? &s.labels : nullptr;
  const cv::Mat* F = masks ? &s.w.foreground : nullptr;
  const std::uint64_t before = realtime::thread_allocations();
  for (auto _ : state) {
    head.clear();
    torso.clear();
    accumulate(head, s.q.bins(), s.near.head, L, 1, F);
    accumulate(torso, s.q.bins(), s.near.torso, L, 1, F);
    benchmark::DoNotOptimize(head.bhattacharyya(model_h) + torso.bhattacharyya(model_t));
  }
  report(state, realtime::thread_allocations() - before);
}

// The OpenCV idiom on the same bin image, restricted to each ellipse's
// bounding box (a full-image mask would scan 77k-307k pixels per ellipse).
void BM_ParticleColour_OpenCV(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  const bool masks = state.range(1) != 0;
  const int n = s.q.binning().bins().size();
  const int channels[] = {0}, hist_size[] = {n};
  const float range[] = {0.f, static_cast<float>(n)};
  const float* ranges[] = {range};
  const cv::Rect image({0, 0}, s.w.calib.image_size);
  auto box = [&](const Ellipse& e) {
    return cv::Rect(cv::Point(cvFloor(e.centre.x - e.half_axes.width), cvFloor(e.centre.y - e.half_axes.height)),
                    cv::Point(cvCeil(e.centre.x + e.half_axes.width) + 1,
                              cvCeil(e.centre.y + e.half_axes.height) + 1)) &
           image;
  };
  const cv::Rect bh = box(s.near.head), bt = box(s.near.torso);
  cv::Mat mask_h(bh.size(), CV_8UC1), mask_t(bt.size(), CV_8UC1), visible, model_h, model_t, head, torso;
  auto histogram = [&](const Ellipse& e, const cv::Rect& b, cv::Mat& mask, cv::Mat& hist) {
    mask.setTo(0);
    cv::ellipse(mask, e.centre - cv::Point2f(b.tl()), e.half_axes, 0, 0, 360, cv::Scalar(255), cv::FILLED);
    if (masks) {
      // Not occluded: label 0 or 1 (self), i.e. label <= 1; and foreground.
      cv::compare(s.labels(b), 1, visible, cv::CMP_LE);
      cv::bitwise_and(mask, visible, mask);
      cv::bitwise_and(mask, s.w.foreground(b), mask);
    }
    const cv::Mat roi = s.q.bins()(b);
    cv::calcHist(&roi, 1, channels, mask, hist, 1, hist_size, ranges);
  };
  histogram(s.near.head, bh, mask_h, model_h);
  histogram(s.near.torso, bt, mask_t, model_t);
  const std::uint64_t before = realtime::thread_allocations();
  for (auto _ : state) {
    histogram(s.near.head, bh, mask_h, head);
    histogram(s.near.torso, bt, mask_t, torso);
    benchmark::DoNotOptimize(cv::compareHist(head, model_h, cv::HISTCMP_BHATTACHARYYA) +
                             cv::compareHist(torso, model_t, cv::HISTCMP_BHATTACHARYYA));
  }
  report(state, realtime::thread_allocations() - before);
}

BENCHMARK(BM_Quantise_Ours)->ArgName("width")->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Quantise_OpenCV)->ArgName("width")->Arg(320)->Arg(640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ParticleColour_Ours)
    ->ArgNames({"width", "masks"})
    ->ArgsProduct({{320, 640}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ParticleColour_OpenCV)
    ->ArgNames({"width", "masks"})
    ->ArgsProduct({{320, 640}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
