// The head nod/shake cue per person and frame: the crop and its gradient,
// Eq. 4.3's 21 comparisons, HM and HeadMotion.fcl, for a face 68 px wide
// (1 m) and 27 px wide (2.5 m) in a 320x240 image.
#include <benchmark/benchmark.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "rapport/perception/head_motion/head_motion.hpp"

using namespace rapport;
namespace hm = rapport::perception::head_motion;
namespace cues = rapport::perception::cues;

static void BM_HeadMotionProcess(benchmark::State& state) {
  const float depth = static_cast<float>(state.range(0)) / 10.f;
  cues::CueSetup setup;
  setup.calib = hal::StereoCalibration::ideal(cv::Size(320, 240), 400.0, 0.12);
  hm::HeadMotionCue cue;
  if (!cue.init(setup)) {
    state.SkipWithError("init failed");
    return;
  }
  cv::Mat tex(440, 520, CV_8UC1);
  cv::RNG(5).fill(tex, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(tex, tex, cv::Size(0, 0), 2.5);
  std::array<cv::Mat, 16> frames;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const int dy = static_cast<int>(std::lround(8.0 *
                                                std::sin(2.0 * 3.14159265 * 1.6 * static_cast<double>(i) / 15.0)));
    frames[i] = tex(cv::Rect(100, 100 - dy, 320, 240)).clone();
  }
  // The silhouette the crop is anchored on: the head and torso at the depth.
  const float zc = depth + 0.11f;
  cv::Mat dmap(240, 320, CV_32FC1, cv::Scalar(5.0)), fg(240, 320, CV_8UC1, cv::Scalar(0));
  const cv::Size head(static_cast<int>(40.f / zc), static_cast<int>(60.f / zc));
  for (cv::Mat* m : {&dmap, &fg}) {
    const cv::Scalar v = m == &dmap ? cv::Scalar(static_cast<double>(depth) + 0.05) : cv::Scalar(255);
    cv::ellipse(*m, cv::Point(160, 100), head, 0, 0, 360, v, cv::FILLED);
    cv::ellipse(*m, cv::Point(160, 100 + 3 * head.height), head * 2, 0, 0, 360, v, cv::FILLED);
  }
  perception::Track track;
  track.head_px = {160.f, 100.f};
  track.depth_m = depth;
  hal::Person out;
  cues::CuePerson p;
  p.track = &track;
  p.out = &out;
  cues::CueFrame f;
  f.depth = &dmap;
  f.foreground = &fg;
  // A whole nod first: the measured frames are the cue's steady state.
  for (const cv::Mat& g : frames) {
    f.gray = &g;
    cue.process(f, p);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    f.gray = &frames[i++ % frames.size()];
    cue.process(f, p);
    cue.report(0, out);
    benchmark::DoNotOptimize(out.head_motion_hm);
  }
  if (out.head_motion != static_cast<std::int8_t>(hal::HeadGesture::Nodding)) state.SkipWithError("not nodding");
}
BENCHMARK(BM_HeadMotionProcess)->Arg(10)->Arg(25)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
