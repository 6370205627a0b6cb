// The head nod/shake cue (thesis Sec. 4.2.2) on a textured face that moves
// inside a still head (a turn: the texture slides, the head stays) or with
// it (a step: the texture and the tracked head move together).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "rapport/perception/fuzzy/fcl.hpp"
#include "rapport/perception/head_motion/head_motion.hpp"
#include "rapport/realtime/alloc_counter.hpp"

using namespace rapport;
using namespace rapport::perception::head_motion;
namespace cues = rapport::perception::cues;

namespace {

constexpr int kW = 320, kH = 240;
constexpr double kFps = 15.0;

// A face-sized random texture, blurred to a face's detail, larger than the
// image so that it can slide.
cv::Mat texture(std::uint64_t seed) {
  cv::Mat t(kH + 300, kW + 300, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(t, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(t, t, cv::Size(0, 0), 2.5);
  cv::normalize(t, t, 0, 255, cv::NORM_MINMAX);
  return t;
}

// The image with the texture moved by (dx, dy) px.
void frame_of(const cv::Mat& tex, int dx, int dy, cv::Mat& out) {
  tex(cv::Rect(150 - dx, 150 - dy, kW, kH)).copyTo(out);
}

GradientImage crop_of(const cv::Mat& gray, cv::Rect2f r) {
  GradientImage g{};
  EXPECT_TRUE(gradient_crop(gray, r, g));
  return g;
}

// One person at 1 m in front of an ideal 320x240 camera (the face is 68 px
// wide), run through the cue frame by frame.
struct Rig {
  cues::CueSetup setup;
  HeadMotionCue cue;
  perception::Track track;
  hal::Person out;
  cv::Mat tex = texture(7), gray, depth, foreground;
  float base_y = 100.f;  // the head centre's row at rest

  Rig() {
    setup.calib = hal::StereoCalibration::ideal(cv::Size(kW, kH), 400.0, 0.12);
    setup.fps = kFps;
    const Status s = cue.init(setup);
    EXPECT_TRUE(s) << s.message();
    cue.start(0);
    track.active = true;
    track.head_px = {160.f, 100.f};
    track.depth_m = 1.0f;
    gray.create(kH, kW, CV_8UC1);
  }
  // The person's silhouette with the head centre at `head`: foreground at
  // the face's depth, a wall at 5 m behind.
  void silhouette(cv::Point2f head) {
    depth.create(kH, kW, CV_32FC1);
    depth.setTo(5.0);
    foreground.create(kH, kW, CV_8UC1);
    foreground.setTo(0);
    const cv::Point c(static_cast<int>(std::lround(head.x)), static_cast<int>(std::lround(head.y)));
    for (cv::Mat* m : {&depth, &foreground}) {
      const cv::Scalar v = m == &depth ? cv::Scalar(1.05) : cv::Scalar(255);
      cv::ellipse(*m, c, cv::Size(36, 54), 0, 0, 360, v, cv::FILLED);                       // 0.20 x 0.30 m at 1.11 m
      cv::ellipse(*m, c + cv::Point(0, 162), cv::Size(72, 108), 0, 0, 360, v, cv::FILLED);  // the torso
    }
  }
  // The texture at (dx, dy) and the tracked head moved by (hx, hy).
  void step(int dx, int dy, float hx = 0.f, float hy = 0.f) {
    frame_of(tex, dx, dy, gray);
    // The tracker follows the face's features; the silhouette, the head.
    track.head_px = {160.f + hx + 0.5f * static_cast<float>(dx - hx), base_y + hy + 0.5f * static_cast<float>(dy - hy)};
    silhouette({160.f + hx, base_y + hy});
    cues::CueFrame f;
    f.gray = &gray;
    f.depth = &depth;
    f.foreground = &foreground;
    cues::CuePerson p;
    p.slot = 0;
    p.track = &track;
    p.out = &out;
    cue.process(f, p);
    cue.report(0, out);
  }
};

// An oscillation like the synthetic world's gestures: amplitude px at hz.
int wave(int i, double amplitude, double hz) {
  return static_cast<int>(std::lround(amplitude * std::sin(2 * std::numbers::pi * hz * i / kFps)));
}

}  // namespace

TEST(HeadMotionCompare, AShiftUpOrDownIsVerticalAndLeftOrRightHorizontal) {
  const cv::Mat tex = texture(1);
  cv::Mat a, b;
  const cv::Rect2f face(120.f, 60.f, 64.f, 80.f);  // four image px per grid px
  frame_of(tex, 0, 0, a);
  const GradientImage before = crop_of(a, face);
  struct Case {
    int dx, dy;
    Direction want;
  };
  for (const Case c : {Case{0, -8, Direction::Up}, Case{0, 8, Direction::Down}, Case{-12, 0, Direction::Left},
                       Case{12, 0, Direction::Right}, Case{0, -20, Direction::Up}}) {
    frame_of(tex, c.dx, c.dy, b);
    const Comparison r = compare(before, crop_of(b, face));
    EXPECT_EQ(r.direction, c.want) << c.dx << "," << c.dy;
    EXPECT_EQ(r.shift, std::abs(c.dx + c.dy) / 4) << c.dx << "," << c.dy;
    EXPECT_LT(std::min(r.sad_vertical, r.sad_horizontal), 0.5f * r.sad_still);
  }
  EXPECT_EQ(hm_curr(Direction::Up), 1.0);
  EXPECT_EQ(hm_curr(Direction::Down), 1.0);
  EXPECT_EQ(hm_curr(Direction::Still), 0.5);
  EXPECT_EQ(hm_curr(Direction::Left), 0.0);
  EXPECT_EQ(hm_curr(Direction::Right), 0.0);
}

TEST(HeadMotionCompare, AStillOrFlatOrNoisyImageIsStill) {
  const cv::Mat tex = texture(2);
  cv::Mat a, b;
  const cv::Rect2f face(100.f, 50.f, 50.f, 62.f);
  frame_of(tex, 0, 0, a);
  EXPECT_EQ(compare(crop_of(a, face), crop_of(a, face)).direction, Direction::Still);
  // Sensor noise of the synthetic camera's size does not move the face.
  cv::Mat noise(a.size(), CV_16SC1);
  cv::RNG(3).fill(noise, cv::RNG::NORMAL, 0, 2.0);
  a.convertTo(b, CV_16SC1);
  b += noise;
  b.convertTo(b, CV_8UC1);
  EXPECT_EQ(compare(crop_of(a, face), crop_of(b, face)).direction, Direction::Still);
  // A diagonal move has no clear winner between the axes.
  frame_of(tex, 8, 8, b);
  EXPECT_EQ(compare(crop_of(a, face), crop_of(b, face)).direction, Direction::Still);
  cv::Mat flat(kH, kW, CV_8UC1, cv::Scalar(128));
  EXPECT_EQ(compare(crop_of(flat, face), crop_of(flat, face)).direction, Direction::Still);
}

TEST(HeadMotionCompare, AFaceMostlyOutsideTheImageIsNotCropped) {
  const cv::Mat tex = texture(4);
  cv::Mat a;
  frame_of(tex, 0, 0, a);
  GradientImage g{};
  EXPECT_TRUE(gradient_crop(a, cv::Rect2f(298.f, 10.f, 30.f, 37.f), g));   // 73% in: sampled with the edge
  EXPECT_FALSE(gradient_crop(a, cv::Rect2f(310.f, 10.f, 30.f, 37.f), g));  // 1/3 in
  EXPECT_FALSE(gradient_crop(cv::Mat(), cv::Rect2f(10.f, 10.f, 30.f, 37.f), g));
}

TEST(HeadMotionCue, NotAnalysedUntilTwoCropsThenHmStartsAtTheFirstValue) {
  Rig r;
  EXPECT_EQ(r.out.head_motion, hal::kNotAnalysed);
  r.step(0, 0);
  EXPECT_EQ(r.out.head_motion, hal::kNotAnalysed);
  EXPECT_EQ(r.out.head_motion_hm, 0.f);
  r.step(0, 0);
  EXPECT_EQ(r.out.head_motion, static_cast<std::int8_t>(hal::HeadGesture::Still));
  EXPECT_FLOAT_EQ(r.out.head_motion_hm, 0.5f);  // "the first value of HMcurr"
  EXPECT_FLOAT_EQ(r.out.head_motion_degree, 1.f);
  r.step(0, 0);
  r.step(0, 0);    // three still comparisons: the head has stood long enough
  r.step(0, -12);  // up by 5 grid px, but a head that looks up once does not nod: S
  EXPECT_FLOAT_EQ(r.out.head_motion_hm, 0.5f);
  r.step(0, 0);  // and back down: D, HM = 0.8 * 0.5 + 0.2 * 1
  EXPECT_FLOAT_EQ(r.out.head_motion_hm, 0.6f);
  r.step(0, -3);  // up by one grid pixel after a move down: jitter, S
  EXPECT_FLOAT_EQ(r.out.head_motion_hm, 0.58f);
  r.step(0, -6);  // and the same move again: U
  EXPECT_FLOAT_EQ(r.out.head_motion_hm, 0.664f);
  r.cue.start(0);
  r.cue.report(0, r.out);
  EXPECT_EQ(r.out.head_motion, hal::kNotAnalysed);
}

TEST(HeadMotionCue, NoddingShakingAndStillHeads) {
  struct Case {
    double ax, ay, hz;
    hal::HeadGesture want;
  };
  // The synthetic world's gestures at 1 m: ~8 px of face travel at 1.6 Hz
  // (nod), ~12 px at 1.3 Hz (shake).
  for (const Case c : {Case{0, 8, 1.6, hal::HeadGesture::Nodding}, Case{12, 0, 1.3, hal::HeadGesture::Shaking},
                       Case{0, 0, 1.0, hal::HeadGesture::Still}}) {
    Rig r;
    int published = 0;
    for (int i = 0; i < 45; ++i) {
      r.step(wave(i, c.ax, c.hz), wave(i, c.ay, c.hz));
      if (i >= 15) published += r.out.head_motion == static_cast<std::int8_t>(c.want) ? 1 : 0;
    }
    EXPECT_EQ(published, 30) << static_cast<int>(c.want);
    EXPECT_GT(r.out.head_motion_degree, 0.5f);
  }
}

TEST(HeadMotionCue, AHeadThatStepsWithoutTurningStaysStill) {
  // The person walks sideways at 0.8 m/s (~21 px per frame at 1 m), then
  // bobs up and down: the tracked head moves with the face, so nothing turns.
  Rig r;
  for (int i = 0; i < 30; ++i) {
    const int dx = i < 15 ? 3 * i : 42, dy = i < 15 ? 0 : wave(i, 8, 1.6);
    r.step(dx, dy, static_cast<float>(dx), static_cast<float>(dy));
    if (i > 0) {
      EXPECT_EQ(r.out.head_motion, static_cast<std::int8_t>(hal::HeadGesture::Still)) << i;
      EXPECT_FLOAT_EQ(r.out.head_motion_hm, 0.5f) << i;
    }
  }
}

TEST(HeadMotionCue, AWalkingHeadIsNotAnalysedEvenWhenItsSilhouetteLags) {
  // The silhouette 6 px a frame to the right, the face 9: every comparison
  // sees the face move right within the head, but the person walks.
  Rig r;
  for (int i = 0; i < 12; ++i) {
    r.step(9 * i, 0, static_cast<float>(6 * i), 0.f);
    if (i > 0) {
      EXPECT_FLOAT_EQ(r.out.head_motion_hm, 0.5f) << i;
    }
  }
  // Standing again, the head shakes: seen once it has stood for 3 frames.
  int shaking = 0;
  for (int i = 0; i < 30; ++i) {
    r.step(99 + wave(i, 12, 1.3), 0, 66.f, 0.f);
    shaking += r.out.head_motion == static_cast<std::int8_t>(hal::HeadGesture::Shaking) ? 1 : 0;
  }
  EXPECT_GE(shaking, 15);
}

TEST(HeadMotionCue, AHeadThatTurnsAwayDoesNotShake) {
  // The face slides 4 px a frame one way inside a still head for a second.
  Rig r;
  for (int i = 0; i < 15; ++i) {
    r.step(-4 * i, 0);
    EXPECT_NE(r.out.head_motion, static_cast<std::int8_t>(hal::HeadGesture::Shaking)) << i;
  }
  EXPECT_GE(r.out.head_motion_hm, 0.5f);
}

TEST(HeadMotionCue, AHeadCutByTheImagesTopStillNods) {
  // The head centre 30 px from the top: its crown (54 px above) is outside
  // the image, so the cue keeps the head's row and centres its columns.
  Rig r;
  r.base_y = 30.f;
  r.step(0, 0);
  int nodding = 0;
  for (int i = 0; i < 30; ++i) {
    r.step(0, wave(i, 8, 1.6));
    nodding += r.out.head_motion == static_cast<std::int8_t>(hal::HeadGesture::Nodding) ? 1 : 0;
  }
  EXPECT_GE(nodding, 15);
  // It walks off sideways, then stands: still.
  for (int i = 1; i <= 20; ++i) r.step(i < 10 ? 5 * i : 45, 0, static_cast<float>(i < 10 ? 5 * i : 45), 0.f);
  EXPECT_EQ(r.out.head_motion, static_cast<std::int8_t>(hal::HeadGesture::Still));
}

TEST(HeadMotionCue, AFaceThatIsLostIsNotComparedAcrossTheGap) {
  Rig r;
  r.step(0, 0);
  r.step(0, 0);
  r.track.depth_m = 40.f;  // 1.7 px: too small to compare
  r.step(0, -6);
  EXPECT_FLOAT_EQ(r.out.head_motion_hm, 0.5f);
  r.track.depth_m = 1.f;
  r.step(0, 0);  // far from the crop before the gap, which is forgotten
  EXPECT_FLOAT_EQ(r.out.head_motion_hm, 0.5f);
}

TEST(HeadMotionCue, ProcessAndReportDoNotAllocate) {
  Rig r;
  r.step(0, 0);  // the silhouette drawn (OpenCV's drawing allocates), the first crop
  std::vector<cv::Mat> frames(60);
  for (int i = 0; i < 60; ++i) frame_of(r.tex, wave(i, 12, 1.3), 0, frames[static_cast<std::size_t>(i)]);
  cues::CueFrame f;
  f.depth = &r.depth;
  f.foreground = &r.foreground;
  cues::CuePerson p;
  p.track = &r.track;
  p.out = &r.out;
  realtime::AllocationScope scope;
  for (const cv::Mat& g : frames) {
    f.gray = &g;
    r.cue.process(f, p);
    r.cue.report(0, r.out);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(r.out.head_motion, static_cast<std::int8_t>(hal::HeadGesture::Shaking));
}

TEST(HeadMotionCue, GatingIsReportedNotApplied) {
  Rig r;
  r.setup.gate_on_interest = true;
  ASSERT_TRUE(r.cue.init(r.setup));
  r.out.interest = 0.2f;
  for (int i = 0; i < 20; ++i) r.step(0, wave(i, 8, 1.6));
  EXPECT_TRUE(r.out.gestures_gated);
  EXPECT_EQ(r.out.head_motion, static_cast<std::int8_t>(hal::HeadGesture::Nodding));
  r.out.interest = 0.9f;
  r.step(0, 0);
  EXPECT_FALSE(r.out.gestures_gated);
}

TEST(HeadMotionFcl, TheDegreesAreTheLabelsMemberships) {
  // config/fuzzy/README.md's sanity table: HM 0 -> Shaking 1; 0.25 ->
  // 0.5/0.5/0; 0.5 -> Still 1; 0.9 -> Still 0.2, Nodding 0.8; 1 -> Nodding 1.
  auto e = fuzzy::load_rule_base("", kRuleBase);
  ASSERT_TRUE(e) << e.message();
  const fuzzy::Engine& engine = e.value();
  fuzzy::Workspace ws = engine.make_workspace();
  const int shaking = engine.output_index("ShakingDegree"), still = engine.output_index("StillDegree"),
            nodding = engine.output_index("NoddingDegree");
  ASSERT_GE(std::min({shaking, still, nodding}), 0);
  struct Row {
    double hm, shaking, still, nodding;
  };
  for (const Row r :
       {Row{0, 1, 0, 0}, Row{0.25, 0.5, 0.5, 0}, Row{0.5, 0, 1, 0}, Row{0.9, 0, 0.2, 0.8}, Row{1, 0, 0, 1}}) {
    std::array<double, 3> out{};
    engine.evaluate(std::span<const double>(&r.hm, 1), out, ws);
    EXPECT_NEAR(out[static_cast<std::size_t>(shaking)], r.shaking, 1e-9) << r.hm;
    EXPECT_NEAR(out[static_cast<std::size_t>(still)], r.still, 1e-9) << r.hm;
    EXPECT_NEAR(out[static_cast<std::size_t>(nodding)], r.nodding, 1e-9) << r.hm;
  }
}

TEST(HeadMotionCue, TheLabelIsTheLargestDegreeHeldByAMargin) {
  Rig r;
  for (int i = 0; i < 30; ++i) r.step(0, wave(i, 8, 1.6));
  ASSERT_EQ(r.out.head_motion, static_cast<std::int8_t>(hal::HeadGesture::Nodding));
  EXPECT_NEAR(r.out.head_motion_degree, 2.f * r.out.head_motion_hm - 1.f, 1e-5f);  // Nodding's membership
  // Then still: HM decays towards 0.5; Still takes over once its degree
  // (2 - 2 HM) beats Nodding's (2 HM - 1) by 0.1, below HM = 0.725.
  float prev = r.out.head_motion_hm;
  for (int i = 0; i < 20 && r.out.head_motion != static_cast<std::int8_t>(hal::HeadGesture::Still); ++i) {
    prev = r.out.head_motion_hm;
    r.step(0, 0);
  }
  ASSERT_EQ(r.out.head_motion, static_cast<std::int8_t>(hal::HeadGesture::Still));
  EXPECT_LT(r.out.head_motion_hm, 0.725f);
  EXPECT_GE(prev, 0.725f);
  EXPECT_NEAR(r.out.head_motion_degree, 2.f - 2.f * r.out.head_motion_hm, 1e-5f);
}
