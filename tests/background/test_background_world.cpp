// The background model in the synthetic world, against the rendered truth
// and against OpenCV's colour-only MOG2 on the same frames.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "world.hpp"

using namespace rapport;
using namespace rapport::test;
using perception::BackgroundConfig;
using perception::BackgroundModel;

namespace {

const Score& pick(const FrameRecord& f, int method, bool away) {
  return (away ? f.away : f.all)[static_cast<std::size_t>(method)];
}

double max_false_rate(const WorldRun& run, int method, double t_from, double t_to, bool away = false) {
  double worst = 0.0;
  for (const FrameRecord& f : run.frames)
    if (f.t >= t_from && f.t < t_to) worst = std::max(worst, pick(f, method, away).false_rate());
  return worst;
}

double mean_false_rate(const WorldRun& run, int method, double t_from, double t_to, bool away = false) {
  double sum = 0.0;
  int n = 0;
  for (const FrameRecord& f : run.frames)
    if (f.t >= t_from && f.t < t_to) {
      sum += pick(f, method, away).false_rate();
      ++n;
    }
  return n ? sum / n : 0.0;
}

void print_table(const WorldRun& run, double min_fraction, bool person1, double t_from, double t_to) {
  for (int m = 0; m < kMethods; ++m)
    print_summary(method_name(m), summarise(run, m, min_fraction, person1, t_from, t_to));
}

drivers::synthetic::SyntheticSource open_source(const Scenario& sc) {
  return drivers::synthetic::SyntheticSource(sc, {drivers::synthetic::Pacing::AsFastAsPossible, {}, 0});
}

}  // namespace

// 24 s at 15 fps: an empty room while learning (2 s), two people walking in,
// one standing still for 12 s while the other crosses behind her, then an
// empty room again. Thresholds sit a few points under the measured values
// (printed) so a regression in any rule shows.
TEST(BackgroundWorld, WalkInPrecisionRecallAndStandingStill) {
#ifdef RAPPORT_SANITIZER
  // As SlowLightingChange: the model's code runs under the sanitizers in
  // test_background and in the detection stage of every end-to-end test.
  GTEST_SKIP() << "a 24 s accuracy run: measured in the release build";
#endif
  const BackgroundConfig cfg;
  const Scenario sc = walk_in_scenario(24.0);
  const WorldRun run = run_world(sc, static_cast<int>(24.0 * kFps), cfg);
  std::printf("StereoBM density %.1f%%\n", 100 * run.stereo_density);
  // The people walk in only after learning: the learnt room is empty.
  ASSERT_EQ(kEnterS * kFps, cfg.learn_frames);
  ASSERT_EQ(run.learning_truth, 0.0);

  std::printf("Per-frame precision / recall, frames with >= 1%% true foreground:\n");
  print_table(run, 0.01, false, 0.0, 1e9);
  std::printf("False foreground, %% of true background, mean / worst frame (away: > %d px from people):\n", kAwayPx);
  for (int m = 0; m < kMethods; ++m)
    std::printf("  %-30s all %.3f / %.3f  away %.3f / %.3f\n", method_name(m), 100 * mean_false_rate(run, m, 0, 24),
                100 * max_false_rate(run, m, 0, 24), 100 * mean_false_rate(run, m, 0, 24, true),
                100 * max_false_rate(run, m, 0, 24, true));
  const Summary truth = summarise(run, OursTruthHoles), stereo = summarise(run, OursStereo);
  const Summary colour = summarise(run, OursColour), mog = summarise(run, Mog2);
  // Measured (320x240, seed 1): truth+holes P 0.995 / R 0.956 (p10 0.991 /
  // 0.932); StereoBM P 0.962 / R 0.976 (p10 0.949 / 0.972). Misses with
  // truth depth are holes over the wall-coloured shirt (colour decides
  // there); StereoBM loses precision to the block window's overhang past
  // people's edges (see `away` below: none far from them).
  ASSERT_GT(truth.frames, 200);
  EXPECT_GT(truth.mean_precision, 0.98);
  EXPECT_GT(truth.p10_precision, 0.97);
  EXPECT_GT(truth.mean_recall, 0.93);
  EXPECT_GT(truth.p10_recall, 0.9);
  EXPECT_GT(stereo.mean_precision, 0.94);
  EXPECT_GT(stereo.p10_precision, 0.92);
  EXPECT_GT(stereo.mean_recall, 0.95);
  EXPECT_GT(stereo.p10_recall, 0.94);
  for (const Summary* s : {&truth, &stereo}) {  // no frame falls apart either
    EXPECT_GT(s->min_precision, 0.9);
    EXPECT_GT(s->min_recall, 0.8);
  }
  // Depth earns its keep: the beige shirt is the wall's colour, and MOG2
  // absorbs whoever stands still.
  EXPECT_GT(truth.mean_recall, colour.mean_recall + 0.1);
  EXPECT_GT(stereo.mean_recall, mog.mean_recall + 0.3);
  for (int m : {OursTruthHoles, OursStereo, OursColour}) EXPECT_LT(max_false_rate(run, m, 0, 24, true), 0.001);

  // Before anyone is in view, and after they have left: nothing.
  for (int m : {OursTruthHoles, OursStereo, OursColour}) {
    EXPECT_LT(max_false_rate(run, m, 0.0, 3.0), 0.002) << method_name(m);
    EXPECT_LT(max_false_rate(run, m, 23.0, 24.0), 0.002) << method_name(m);
  }

  // Person 1 stands still from 4.5 s to 16.5 s: her recall 10 s later.
  std::printf("Person 1 standing still, first second (5-6 s):\n");
  print_table(run, 0, true, 5.0, 6.0);
  std::printf("... and 10 s later (15.5-16.5 s):\n");
  print_table(run, 0, true, 15.5, 16.5);
  for (int m : {OursTruthHoles, OursStereo}) {
    const Summary early = summarise(run, m, 0, true, 5.0, 6.0), late = summarise(run, m, 0, true, 15.5, 16.5);
    ASSERT_GT(late.frames, 10);
    EXPECT_GT(late.min_recall, 0.85) << method_name(m);
    EXPECT_GT(late.mean_recall, early.mean_recall - 0.03) << method_name(m);
  }
}

// The lighting gain goes 1.0 -> 0.7 -> 1.0 over 40 s with the same people:
// the false-foreground rate stays near the constant-light level.
TEST(BackgroundWorld, SlowLightingChange) {
#ifdef RAPPORT_SANITIZER
  // 600 rendered frames and four models per frame take minutes under the
  // sanitizers and run no code path the walk-in test does not: the release
  // build measures the adaptation, the sanitizer build the memory safety.
  GTEST_SKIP() << "a 40 s accuracy run: measured in the release build";
#endif
  const BackgroundConfig cfg;
  Scenario sc = walk_in_scenario(40.0);
  sc.lighting.gain = {{0.0, 1.0}, {20.0, 0.7}, {40.0, 1.0}};
  const WorldRun run = run_world(sc, static_cast<int>(40.0 * kFps), cfg);
  double worst_gain_error = 0.0;
  for (const FrameRecord& f : run.frames) {
    const double truth = drivers::synthetic::sample(sc.lighting.gain, f.t, 1.0);
    const double learnt = drivers::synthetic::sample(sc.lighting.gain, 1.0, 1.0);  // mid-learning
    worst_gain_error = std::max(worst_gain_error, std::fabs(f.gain - truth / learnt));
  }
  std::printf("worst error of the tracked gain: %.3f\n", worst_gain_error);
  std::printf("False foreground, %% of true background, mean / worst frame (away: > %d px from people):\n", kAwayPx);
  for (int m = 0; m < kMethods; ++m)
    std::printf("  %-30s all %.3f / %.3f  away %.3f / %.3f  dim 15-25 s away %.3f / %.3f  empty 23-40 s %.3f / %.3f\n",
                method_name(m), 100 * mean_false_rate(run, m, 0, 40), 100 * max_false_rate(run, m, 0, 40),
                100 * mean_false_rate(run, m, 0, 40, true), 100 * max_false_rate(run, m, 0, 40, true),
                100 * mean_false_rate(run, m, 15, 25, true), 100 * max_false_rate(run, m, 15, 25, true),
                100 * mean_false_rate(run, m, 23, 40), 100 * max_false_rate(run, m, 23, 40));
  std::printf("Precision / recall under the changing light:\n");
  print_table(run, 0.01, false, 0.0, 1e9);
  EXPECT_LT(worst_gain_error, 0.03);
  for (int m : {OursTruthHoles, OursStereo, OursColour}) {
    EXPECT_LT(max_false_rate(run, m, 0, 40, true), 0.005) << method_name(m);
    EXPECT_LT(mean_false_rate(run, m, 0, 40, true), 0.001) << method_name(m);
    EXPECT_LT(max_false_rate(run, m, 23, 40), 0.001) << method_name(m) << ": empty room";
  }
  // All false foreground, incl. the stereo overhang at people's edges, which
  // the light does not change (compare the constant-light test).
  EXPECT_LT(mean_false_rate(run, OursTruthHoles, 0, 40), 0.002);
  EXPECT_LT(mean_false_rate(run, OursStereo, 0, 40), 0.006);
  // As under constant light (the walk-in test), within a point.
  const Summary truth = summarise(run, OursTruthHoles), stereo = summarise(run, OursStereo);
  EXPECT_GT(truth.mean_precision, 0.98);
  EXPECT_GT(truth.mean_recall, 0.93);
  EXPECT_GT(stereo.mean_precision, 0.94);
  EXPECT_GT(stereo.mean_recall, 0.95);
}

// NaN depth is never evidence: an empty room learnt with holes, then shown
// with half its pixels more unmatched in moving blobs, stays background.
// Ghosts heal: a person stands in view from the first frame, so the model
// learns them, and walks out at 4 s (gone from view by about 6.5 s). The
// wall they uncover is foreground until the heal rule has seen its farther
// depth for heal_frames frames. What is left is where the wall has no
// stereo (the fixed holes stand in for textureless surfaces), which this
// rule cannot see: in the detector, forget() covers the people it finds
// there. With healing off the whole ghost stays.
TEST(BackgroundWorld, TheWallAPersonPresentWhileLearningUncoversHeals) {
#ifdef RAPPORT_SANITIZER
  GTEST_SKIP() << "a 14 s accuracy run: measured in the release build";
#endif
  const Scenario sc = room_with(R"(
[[person]]
id = 1
skin_tone = 2
head_height_m = 1.6
shirt_color = [60, 90, 150]
path = [[0.0, -0.2, 2.5], [4.0, -0.2, 2.5], [6.5, 2.8, 2.5], [14.0, 2.8, 2.5]]
)",
                                "background_ghost", 14.0);
  BackgroundConfig healing, frozen;
  frozen.heal_frames = 0;
  const WorldRun run = run_world(sc, static_cast<int>(14.0 * kFps), healing);
  const WorldRun off = run_world(sc, static_cast<int>(14.0 * kFps), frozen);
  // The person stood in view while the model learnt.
  ASSERT_GT(run.learning_truth, 0.05);
  const double heal_s = healing.heal_frames / kFps;
  for (double t = 4.0; t < 14.0; t += 1.0)
    std::printf(
        "t %4.1f-%4.1f s: false foreground %.2f%% (StereoBM) / %.2f%% (truth + holes), healing off %.2f%% / %.2f%%\n",
        t, t + 1, 100 * mean_false_rate(run, OursStereo, t, t + 1),
        100 * mean_false_rate(run, OursTruthHoles, t, t + 1), 100 * mean_false_rate(off, OursStereo, t, t + 1),
        100 * mean_false_rate(off, OursTruthHoles, t, t + 1));
  // Gone from view at 6.5 s; healed heal_frames later, with a second of
  // margin for the pixels uncovered last.
  const double healed_by = 6.5 + heal_s + 1.0;
  for (int m : {OursTruthHoles, OursStereo}) {
    EXPECT_GT(mean_false_rate(off, m, 5.0, 6.0), 0.02) << method_name(m) << ": a ghost to heal";
    EXPECT_GT(mean_false_rate(off, m, 12.0, 14.0), 0.02) << method_name(m) << ": without healing it stays";
    EXPECT_LT(max_false_rate(run, m, healed_by, 14.0), 0.1 * mean_false_rate(off, m, 5.0, 6.0)) << method_name(m);
  }
}

TEST(BackgroundWorld, UnmatchedPixelsNeverBecomeForegroundByThemselves) {
  const Scenario sc = without_people(walk_in_scenario(10.0));
  auto src = open_source(sc);
  ASSERT_TRUE(src.open());
  const BackgroundConfig cfg;
  BackgroundModel m;
  ASSERT_TRUE(m.init(cfg, src.frame_size()));
  const Holes holes(src.frame_size(), 0.2, 3);
  hal::StereoFrame f;
  cv::Mat depth;
  for (int i = 0; i < cfg.learn_frames; ++i) {
    ASSERT_EQ(src.render(static_cast<std::uint64_t>(i), f), hal::GrabStatus::Ok);
    holes.apply(f.truth.depth_m, static_cast<std::uint64_t>(i), depth);
    ASSERT_TRUE(m.apply(f.right, depth));
  }
  ASSERT_TRUE(m.ready());
  std::int64_t fg_in_holes = 0, holes_seen = 0;
  double worst = 0.0;
  for (int i = cfg.learn_frames; i < cfg.learn_frames + 30; ++i) {
    ASSERT_EQ(src.render(static_cast<std::uint64_t>(i), f), hal::GrabStatus::Ok);
    // The learnt holes stay (a textureless surface stays unmatched), and half
    // the image more goes unmatched in blobs that move every frame.
    const cv::Mat unmatched = blob_mask(src.frame_size(), 0.5, 1000 + static_cast<std::uint64_t>(i));
    holes.apply(f.truth.depth_m, static_cast<std::uint64_t>(i), depth);
    depth.setTo(std::numeric_limits<double>::quiet_NaN(), unmatched);
    ASSERT_TRUE(m.apply(f.right, i % 5 == 0 ? cv::Mat() : depth));  // and some frames colour only
    cv::Mat both;
    cv::bitwise_and(m.foreground(), unmatched, both);
    fg_in_holes += cv::countNonZero(both);
    holes_seen += cv::countNonZero(unmatched);
    worst = std::max(worst, m.foreground_fraction());
  }
  std::printf("foreground among unmatched pixels: %lld of %lld; worst frame %.3f%%\n",
              static_cast<long long>(fg_in_holes), static_cast<long long>(holes_seen), 100 * worst);
  EXPECT_LT(static_cast<double>(fg_in_holes), 1e-4 * static_cast<double>(holes_seen));
  EXPECT_LT(worst, 0.001);
}

// reset() relearns: a box moved into the room is foreground until the model
// is reset and has learnt the room with the box in it.
TEST(BackgroundWorld, ResetRelearnsAMovedObject) {
  const Scenario room = without_people(walk_in_scenario(10.0));
  Scenario moved = room;
  drivers::synthetic::BoxSpec box;
  box.x = -0.5;
  box.z = 3.0;
  box.width = 0.6;
  box.height = 0.9;
  box.bgr = {60, 160, 90};
  moved.furniture.push_back(box);
  auto a = open_source(room), b = open_source(moved);
  ASSERT_TRUE(a.open());
  ASSERT_TRUE(b.open());
  hal::StereoFrame fa, fb;
  ASSERT_EQ(a.render(0, fa), hal::GrabStatus::Ok);
  const cv::Mat empty = fa.truth.depth_m.clone();

  const BackgroundConfig cfg;
  BackgroundModel m;
  ASSERT_TRUE(m.init(cfg, a.frame_size()));
  const Holes holes(a.frame_size(), 0.2, 5);
  cv::Mat depth, truth;
  const auto feed = [&](drivers::synthetic::SyntheticSource& src, int i) {
    ASSERT_EQ(src.render(static_cast<std::uint64_t>(i), fb), hal::GrabStatus::Ok);
    holes.apply(fb.truth.depth_m, static_cast<std::uint64_t>(i), depth);
    ASSERT_TRUE(m.apply(fb.right, depth));
  };
  for (int i = 0; i < cfg.learn_frames; ++i) feed(a, i);
  feed(b, 40);
  truth_foreground(fb.truth.depth_m, empty, truth);
  const Score before = score(m.foreground(), truth);
  ASSERT_GT(before.tp + before.fn, 2000) << "the box must be in view";
  m.reset();
  EXPECT_FALSE(m.ready());
  EXPECT_EQ(cv::countNonZero(m.foreground()), 0);
  for (int i = 0; i < cfg.learn_frames; ++i) feed(b, 50 + i);
  ASSERT_TRUE(m.ready());
  feed(b, 90);
  const Score after = score(m.foreground(), truth);
  std::printf("box pixels foreground: %.1f%% before reset, %.1f%% after relearning\n", 100 * before.recall(),
              100 * after.recall());
  EXPECT_GT(before.recall(), 0.95);
  EXPECT_LT(after.recall(), 0.01);
  EXPECT_LT(m.foreground_fraction(), 0.002);
}
