// The depth gate on the synthetic world (GENKI faces, truth depth): the same
// true faces for a fraction of the windows, the metric width of a detection
// window on a face, recall against distance, and no per-frame allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numeric>

#include "faces_test_util.hpp"
#include "rapport/realtime/alloc_counter.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

bool found(std::span<const FaceCandidate> dets, const cv::Rect& truth) {
  for (const FaceCandidate& c : dets)
    if (test::matches_truth(c.rect, truth)) return true;
  return false;
}

// Sanitizer builds run the sweeps on fewer people (they are 10x slower there).
#ifdef RAPPORT_SANITIZER
constexpr int kSweepVariants = 3;
#else
constexpr int kSweepVariants = 8;
#endif

#define REQUIRE_DATA()                                                                      \
  do {                                                                                      \
    if (!test::cascade_present()) GTEST_SKIP() << "opencv-data not installed";              \
    if (!test::genki_present()) GTEST_SKIP() << "../shared/data/faces/genki4k not present"; \
  } while (0)

}  // namespace

// Two people at 1-2 m per frame, where today's renderer gives 40+ px faces:
// every face the ungated search finds, the gated ones find too. Like for like
// (the same native pyramid levels) the depth gate evaluates a fraction of the
// windows; what is left is mostly the people's own bodies, which are at the
// faces' depth. The far-face search (upscaled levels, which the ungated
// search has not got at all) is reported on its own: it covers every far
// surface of the room, which a foreground mask (here a perfect one) removes.
TEST(FaceDepthGate, FindsTheSameFacesWithFarFewerWindows) {
  REQUIRE_DATA();
  const double pairs[][2] = {{1.0, 1.3}, {1.2, 2.0}, {1.5, 1.5}, {1.6, 1.1}, {2.0, 1.4}, {1.8, 1.0}};
  FaceDetectorConfig native;
  native.upscale_small_faces = false;
  FaceDetector det, det_native;
  ASSERT_TRUE(det.init(FaceDetectorConfig{}, {320, 240}, 400));
  ASSERT_TRUE(det_native.init(native, {320, 240}, 400));
  enum { kUngated, kGated, kGatedFar, kGatedFg, kModes };
  const char* names[kModes] = {"ungated", "depth-gated", "depth-gated + far search", "+ foreground mask"};
  std::int64_t windows[kModes] = {};
  int hits[kModes] = {}, truths = 0;
  int seed = 300;
  for (const auto& p : pairs) {
    test::SyntheticFrame f;
    ASSERT_TRUE(test::render(test::genki_scenario({{-0.22 * p[0], p[0]}, {0.22 * p[1], p[1]}}, seed++), f, true));
    ASSERT_EQ(f.faces.size(), 2u);
    for (int m = 0; m < kModes; ++m) {
      FaceDetector& d = m >= kGatedFar ? det : det_native;
      const auto found_faces = d.detect(f.gray, m == kUngated ? cv::Mat() : f.depth,
                                        m == kGatedFg ? f.foreground : cv::Mat());
      windows[m] += d.stats().windows_evaluated;
      for (std::size_t i = 0; i < f.faces.size(); ++i) hits[m] += found(found_faces, f.faces[i]);
      // A gated candidate carries the depth the gate used: the face's.
      if (m == kGated)
        for (const FaceCandidate& c : found_faces)
          for (std::size_t i = 0; i < f.faces.size(); ++i)
            if (test::matches_truth(c.rect, f.faces[i])) {
              EXPECT_NEAR(c.depth_m, f.distances[i], 0.25);
            }
    }
    truths += static_cast<int>(f.faces.size());
  }
  const double n = static_cast<double>(std::size(pairs));
  std::printf("%d true faces at 1-2 m, 320x240:\n", truths);
  for (int m = 0; m < kModes; ++m)
    std::printf("  %-26s found %2d  windows/frame %6.0f  (%.3f of ungated)\n", names[m], hits[m],
                static_cast<double>(windows[m]) / n,
                static_cast<double>(windows[m]) / static_cast<double>(windows[kUngated]));
  EXPECT_GE(hits[kUngated], truths - 1);
  for (int m = kGated; m < kModes; ++m) EXPECT_EQ(hits[m], hits[kUngated]) << names[m];
  EXPECT_LT(windows[kGated], windows[kUngated] * 30 / 100);
  EXPECT_LT(windows[kGatedFar], windows[kUngated] * 55 / 100);
  EXPECT_LT(windows[kGatedFg], windows[kGatedFar] * 80 / 100);
}

// The window a frontal cascade puts on a face, in metres (w * Z / f, Z the
// truth depth at the rect centre), ungated, over 0.8-2 m. The default
// face_width_m must be this measurement.
TEST(FaceWidth, MeasuredOnSyntheticFaces) {
  REQUIRE_DATA();
  FaceDetector det;
  ASSERT_TRUE(det.init(test::ungated_config(), {320, 240}, 400));
  std::vector<double> widths;
  int seed = 500;
  for (double z : {0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0})
    for (int v = 0; v < kSweepVariants; ++v) {
      test::SyntheticFrame f;
      ASSERT_TRUE(test::render(test::genki_scenario({{(-0.2 + 0.4 * v / kSweepVariants) * z, z}}, seed++), f));
      if (f.faces.empty()) continue;
      for (const FaceCandidate& c : det.detect(f.gray, {}, {})) {
        if (!test::matches_truth(c.rect, f.faces[0])) continue;
        const float zc = f.depth.at<float>(c.rect.y + c.rect.height / 2, c.rect.x + c.rect.width / 2);
        widths.push_back(c.rect.width * static_cast<double>(zc) / f.focal);
      }
    }
  ASSERT_GE(widths.size(), static_cast<std::size_t>(4 * kSweepVariants));
  const double mean = std::accumulate(widths.begin(), widths.end(), 0.0) / static_cast<double>(widths.size());
  double var = 0;
  for (double w : widths) var += (w - mean) * (w - mean);
  const double sd = std::sqrt(var / static_cast<double>(widths.size() - 1));
  const auto [mn, mx] = std::minmax_element(widths.begin(), widths.end());
  std::printf("face window width on %zu detections: mean %.3f m, sd %.3f m, range %.3f-%.3f m "
              "(default face_width_m %.3f)\n",
              widths.size(), mean, sd, *mn, *mx, static_cast<double>(FaceDetectorConfig{}.face_width_m));
  EXPECT_NEAR(FaceDetectorConfig{}.face_width_m, mean, 0.01);
  // The default tolerance covers the spread with a wide margin (stereo noise
  // on real depth adds to it).
  EXPECT_LT(3 * sd, static_cast<double>(FaceDetectorConfig{}.width_tolerance) * mean);
}

// Recall against distance, one frontal person per render: natively (gates
// off) and gated with the 2x upscaled search for faces under 24 px.
TEST(FaceDepthGate, RecallAgainstDistance) {
  REQUIRE_DATA();
  FaceDetector det;
  ASSERT_TRUE(det.init(FaceDetectorConfig{}, {320, 240}, 400));
  constexpr int kVariants = kSweepVariants;
  std::printf("distance  face px  recall ungated  recall gated+2x  windows ungated  windows gated\n");
  int seed = 700;
  for (double z : {1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0}) {
    int hu = 0, hg = 0, n = 0;
    double px = 0, wu = 0, wg = 0;
    for (int v = 0; v < kVariants; ++v) {
      test::SyntheticFrame f;
      ASSERT_TRUE(test::render(test::genki_scenario({{(-0.2 + 0.4 * v / (kVariants - 1)) * z, z}}, seed++), f));
      if (f.faces.empty()) continue;
      ++n;
      px += f.faces[0].width;
      hu += found(det.detect(f.gray, {}, {}), f.faces[0]);
      wu += static_cast<double>(det.stats().windows_evaluated);
      hg += found(det.detect(f.gray, f.depth, {}), f.faces[0]);
      wg += static_cast<double>(det.stats().windows_evaluated);
    }
    ASSERT_GT(n, 0);
    std::printf("%6.1f m  %7.1f  %13.0f%%  %14.0f%%  %15.0f  %13.0f\n", z, px / n, 100.0 * hu / n, 100.0 * hg / n,
                wu / n, wg / n);
    if (z <= 2.0) {
      EXPECT_GE(hu, n - 1) << z << " m";
      EXPECT_GE(hg, n - 1) << z << " m";
    }
    // The gate never costs recall where the native search works.
    EXPECT_GE(hg, hu - 1) << z << " m";
  }
}

// A foreground mask limits the search to window centres on foreground.
TEST(FaceDepthGate, ForegroundMaskRestrictsTheSearch) {
  REQUIRE_DATA();
  test::SyntheticFrame f;
  ASSERT_TRUE(test::render(test::genki_scenario({{-0.3, 1.4}, {0.3, 1.4}}, 41), f));
  ASSERT_EQ(f.faces.size(), 2u);
  FaceDetector det;
  ASSERT_TRUE(det.init(FaceDetectorConfig{}, {320, 240}, 400));
  ASSERT_TRUE(found(det.detect(f.gray, f.depth, {}), f.faces[0]));
  ASSERT_TRUE(found(det.detect(f.gray, f.depth, {}), f.faces[1]));
  const std::int64_t all = det.stats().windows_evaluated;
  cv::Mat fg(f.gray.size(), CV_8U, cv::Scalar(0));
  const cv::Rect t = f.faces[0];
  fg(cv::Rect(t.x - t.width / 2, t.y - t.height / 2, 2 * t.width, 2 * t.height) & cv::Rect({0, 0}, fg.size())) = 255;
  const auto d = det.detect(f.gray, f.depth, fg);
  EXPECT_TRUE(found(d, f.faces[0]));
  EXPECT_FALSE(found(d, f.faces[1]));
  EXPECT_LT(det.stats().windows_evaluated, all / 2);
  EXPECT_GT(det.stats().windows_gated, 0);
}

// After init() nothing in detect() touches the heap, whatever the gates.
TEST(FaceDetector, DetectDoesNotAllocate) {
  REQUIRE_DATA();
  test::SyntheticFrame f;
  ASSERT_TRUE(test::render(test::genki_scenario({{-0.3, 1.2}, {0.4, 3.5}}, 9), f));
  FaceDetectorConfig cfg;
  cfg.search_unknown_depth = true;
  FaceDetector det;
  ASSERT_TRUE(det.init(cfg, {320, 240}, 400));
  cv::Mat fg(f.gray.size(), CV_8U, cv::Scalar(255));
  cv::Mat holes = f.depth.clone();
  holes(cv::Rect(100, 50, 60, 60)) = NAN;  // unknown-depth region
  const cv::Mat wrong(10, 10, CV_8U, cv::Scalar(0));
  std::size_t found_total = det.detect(f.gray, f.depth, fg).size();  // the first call may warm up
  const auto before = realtime::thread_allocations();
  std::int64_t far = 0, near_only = 0;
  for (int i = 0; i < 5; ++i) {
    found_total += det.detect(f.gray, f.depth, fg).size();
    far += det.stats().windows_evaluated;
    det.set_far_search(false);  // the budget knob is allocation-free too
    found_total += det.detect(f.gray, f.depth, fg).size();
    near_only += det.stats().windows_evaluated;
    det.set_far_search(true);
    found_total += det.detect(f.gray, holes, {}).size();
    found_total += det.detect(f.gray, {}, {}).size();
    found_total += det.detect(wrong, {}, {}).size();
  }
  const auto allocations = realtime::thread_allocations() - before;
  EXPECT_LT(near_only, far);  // a person at 3.5 m: the far search has work
  std::printf("detect(): %llu allocations over 25 calls (%zu candidates)\n",
              static_cast<unsigned long long>(allocations), found_total);
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(found_total, 0u);
}

// A window budget smaller than one pyramid level, with resume_rows: each
// frame resumes the level at the row where the last one stopped (less a few
// rows of overlap), so every window is searched within a cycle and a face low
// in the image is found. Without it, a level that alone used the budget is
// left for the next one, and its lower rows are never searched.
TEST(FaceBudget, ALevelLargerThanTheBudgetIsResumedWhereItStopped) {
  REQUIRE_DATA();
  test::SyntheticFrame f;
  ASSERT_TRUE(test::render(test::genki_scenario({{0.1, 1.4}}, 77), f));
  ASSERT_EQ(f.faces.size(), 1u);
  FaceDetectorConfig cfg = test::ungated_config();
  FaceDetector unbounded;
  ASSERT_TRUE(unbounded.init(cfg, f.gray.size(), f.focal));
  ASSERT_TRUE(found(unbounded.detect(f.gray, cv::Mat(), cv::Mat()), f.faces[0]));
  const std::int64_t all = unbounded.stats().windows_evaluated;

  cfg.max_windows = 500;
  cfg.resume_rows = true;
  FaceDetector bounded;
  ASSERT_TRUE(bounded.init(cfg, f.gray.size(), f.focal));
  // A cycle: every window once, with the overlap rows searched again (at
  // most as many as the budget: without room for them a frame resumes
  // without) and one partial frame per level.
  const std::int64_t cycle = 2 * all / cfg.max_windows + bounded.levels() + 1;
  int first_hit = -1, hits = 0;
  for (int frame = 0; frame < cycle; ++frame) {
    const bool hit = found(bounded.detect(f.gray, cv::Mat(), cv::Mat()), f.faces[0]);
    EXPECT_LE(bounded.stats().windows_evaluated, cfg.max_windows + 320);  // the budget, give or take a row
    if (hit && first_hit < 0) first_hit = frame;
    hits += hit;
  }
  std::printf("%lld windows unbounded; budget %d: face first found at frame %d of a %lld-frame cycle, %d hits\n",
              static_cast<long long>(all), cfg.max_windows, first_hit, static_cast<long long>(cycle), hits);
  EXPECT_GE(first_hit, 0);

  // Without resume_rows the rows below the first 500 windows of a level
  // never come: the face is not found in a cycle.
  cfg.resume_rows = false;
  FaceDetector skipping;
  ASSERT_TRUE(skipping.init(cfg, f.gray.size(), f.focal));
  int skipped_hits = 0;
  for (int frame = 0; frame < cycle; ++frame)
    skipped_hits += found(skipping.detect(f.gray, cv::Mat(), cv::Mat()), f.faces[0]);
  EXPECT_EQ(skipped_hits, 0);
}
