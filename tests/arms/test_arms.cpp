// The arms cue (perception/arms, thesis Sec. 4.2.1): the regions read from a
// drawn silhouette and depth, the moving test over the window, and the cue
// as the pipeline runs it (occlusion map, RAP/RAM, smoothing, gating), with
// no allocation per frame.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "rapport/perception/arms/arms_cue.hpp"
#include "rapport/perception/people/occlusion_map.hpp"
#include "rapport/realtime/alloc_counter.hpp"

using namespace rapport;
using namespace rapport::perception;
using namespace rapport::perception::arms;

namespace {

constexpr float kZ = 2.5f;  // the person's depth: 160 px per metre at f = 400
const cv::Point2f kHead(160.f, 80.f);

// A person facing the camera at kZ, head at kHead, arms down, drawn into
// depth (metres, NaN where nothing) and foreground; arms are added by the
// tests (copies are deep, so each test draws on its own). Pixel of a body point x metres to the image's right, y metres up.
struct Scene {
  hal::StereoCalibration calib = hal::StereoCalibration::ideal({320, 240}, 400.0, 0.12);
  cv::Mat depth{240, 320, CV_32FC1, cv::Scalar(std::numeric_limits<double>::quiet_NaN())};
  cv::Mat foreground{240, 320, CV_8UC1, cv::Scalar(0)};

  cv::Point px(float x, float y) const {
    const float s = static_cast<float>(calib.fx) / kZ;
    return {static_cast<int>(std::lround(kHead.x + x * s)), static_cast<int>(std::lround(kHead.y - y * s))};
  }
  void box(float x0, float y0, float x1, float y1, float z) {
    cv::rectangle(depth, cv::Rect(px(x0, y1), px(x1, y0)), cv::Scalar(static_cast<double>(z)), cv::FILLED);
    cv::rectangle(foreground, cv::Rect(px(x0, y1), px(x1, y0)), cv::Scalar(255), cv::FILLED);
  }
  // An arm from the shoulder at angle `deg` from straight up, toward the
  // image's right (side 0, the person's left) or left.
  void arm(int side, float deg, float z = kZ) {
    const float sx = side == 0 ? 1.f : -1.f;
    const float a = deg * static_cast<float>(M_PI / 180.0);
    const cv::Point from = px(sx * 0.19f, -0.23f),
                    to = px(sx * (0.19f + 0.55f * std::sin(a)), -0.23f + 0.55f * std::cos(a));
    const int width = static_cast<int>(0.11f * static_cast<float>(calib.fx) / kZ);
    cv::line(depth, from, to, cv::Scalar(static_cast<double>(z)), width);
    cv::line(foreground, from, to, cv::Scalar(255), width);
  }
  Scene(const Scene& o) : calib(o.calib), depth(o.depth.clone()), foreground(o.foreground.clone()) {}
  Scene& operator=(const Scene&) = delete;
  Scene() {
    box(-0.10f, -0.15f, 0.10f, 0.15f, kZ);    // head
    box(-0.20f, -0.95f, 0.20f, -0.17f, kZ);   // torso
    box(-0.20f, -0.80f, -0.12f, -0.25f, kZ);  // arms down, against the torso
    box(0.12f, -0.80f, 0.20f, -0.25f, kZ);
  }
};

// The labels an occlusion map would give: the person's foreground as 1.
cv::Mat labels_of(const Scene& s) {
  cv::Mat l(s.foreground.size(), CV_8UC1, cv::Scalar(0));
  l.setTo(1, s.foreground);
  return l;
}

ArmRegions regions(const Scene& s) {
  ArmRegions r;
  EXPECT_TRUE(r.init(ArmsConfig{}, s.calib));
  return r;
}

}  // namespace

TEST(ArmRegions, ARaisedArmFillsTheRaisedCellsOfItsSideOnly) {
  Scene s;
  s.arm(0, 20.f);
  ArmRegions r = regions(s);
  const ArmsMeasurement m = r.measure(s.depth, labels_of(s), s.foreground, kHead, kZ, 1);
  ASSERT_TRUE(m.valid);
  EXPECT_NEAR(m.torso_depth_m, kZ, 0.02f);
  EXPECT_GE(m.side[0].raised.count(), 5u);
  EXPECT_EQ(m.side[1].raised.count(), 0u);
  EXPECT_EQ(m.side[0].extended_area_m2, 0.f);
  EXPECT_EQ(m.side[1].extended_area_m2, 0.f);
}

TEST(ArmRegions, ArmsDownAndTheHeadLeaveTheRegionsEmpty) {
  Scene s;
  ArmRegions r = regions(s);
  const ArmsMeasurement m = r.measure(s.depth, labels_of(s), s.foreground, kHead, kZ, 1);
  ASSERT_TRUE(m.valid);
  for (const SideCells& c : m.side) {
    EXPECT_EQ(c.raised.count(), 0u);
    EXPECT_EQ(c.extended_area_m2, 0.f);
  }
}

TEST(ArmRegions, AnArmHeldForwardIsNearerThanTheTorso) {
  Scene s;
  s.box(-0.26f, -0.32f, -0.12f, -0.18f, kZ - 0.45f);  // the right arm, end on, 45 cm nearer
  ArmRegions r = regions(s);
  const ArmsMeasurement m = r.measure(s.depth, labels_of(s), s.foreground, kHead, kZ, 1);
  EXPECT_GT(m.side[1].extended_area_m2, 0.01f);
  EXPECT_EQ(m.side[0].extended_area_m2, 0.f);
  EXPECT_EQ(m.side[1].raised.count(), 0u);
}

TEST(ArmRegions, SomeonePassingInFrontIsNoExtendedArm) {
  Scene s;
  // A passer-by the tracker does not follow, 60 cm nearer, across the
  // person's left side from the chest down: unclaimed foreground, ahead.
  s.box(0.02f, -1.0f, 0.45f, -0.25f, kZ - 0.6f);
  cv::Mat labels = labels_of(s);
  labels.setTo(0, s.depth < static_cast<double>(kZ - 0.3f));
  ArmRegions r = regions(s);
  const ArmsMeasurement m = r.measure(s.depth, labels, s.foreground, kHead, kZ, 1);
  EXPECT_TRUE(m.side[0].blocked);
  EXPECT_EQ(m.side[0].extended.count(), 0u);
  EXPECT_EQ(m.side[0].extended_area_m2, 0.f);
  EXPECT_FALSE(m.side[1].blocked);
  // An arm held forward is not blocked, though it is unclaimed too.
  Scene a;
  a.box(-0.26f, -0.32f, -0.12f, -0.18f, kZ - 0.45f);
  cv::Mat la = labels_of(a);
  la.setTo(0, a.depth < static_cast<double>(kZ - 0.3f));
  const ArmsMeasurement arm = r.measure(a.depth, la, a.foreground, kHead, kZ, 1);
  EXPECT_FALSE(arm.side[1].blocked);
  EXPECT_GT(arm.side[1].extended_area_m2, 0.01f);
}

TEST(ArmRegions, AnotherPersonsPixelsAreNotAnArm) {
  Scene s;
  s.arm(0, 20.f);
  cv::Mat labels = labels_of(s);
  // Someone nearer owns the pixels beside the head.
  cv::rectangle(labels, cv::Rect(s.px(0.12f, 0.7f), s.px(0.8f, -0.12f)), cv::Scalar(2), cv::FILLED);
  ArmRegions r = regions(s);
  EXPECT_EQ(r.measure(s.depth, labels, s.foreground, kHead, kZ, 1).side[0].raised.count(), 0u);
}

TEST(ArmRegions, RefusesWhatItCannotRead) {
  Scene s;
  ArmRegions r = regions(s);
  EXPECT_FALSE(r.measure(s.depth, labels_of(s), s.foreground, kHead, kZ, 0).valid);  // no label
  EXPECT_FALSE(r.measure(s.depth, labels_of(s), s.foreground, kHead, 0.f, 1).valid);
  EXPECT_FALSE(r.measure(cv::Mat(), labels_of(s), s.foreground, kHead, kZ, 1).valid);
  ArmsConfig bad;
  bad.cell_m = 0.01f;  // more cells than a region holds
  EXPECT_FALSE(ArmRegions().init(bad, s.calib));
}

TEST(ArmWindow, StillCellsAreAStaticArmAndSweptCellsAMovingOne) {
  const ArmDegrees d;
  CellWindow still, sweep, none;
  for (CellWindow* w : {&still, &sweep, &none}) w->set_capacity(8);
  for (int f = 0; f < 8; ++f) {
    Cells a, b;
    for (int k = 0; k < 8; ++k) a.set(10 + static_cast<std::size_t>(k));
    for (int k = 0; k < 6; ++k)
      b.set(6 * static_cast<std::size_t>(f) + static_cast<std::size_t>(k));  // moves 6 cells a frame
    still.push(a);
    sweep.push(b);
    none.push(Cells{});
  }
  const ArmEstimate s = estimate_arm(still, none, 0.f, d);
  EXPECT_EQ(s.raised, 1.f);
  EXPECT_EQ(s.moving_raised, 0.f);
  const ArmEstimate m = estimate_arm(sweep, none, 0.f, d);
  EXPECT_EQ(m.moving_raised, 1.f);
  EXPECT_EQ(m.raised, 0.f);
  EXPECT_EQ(arm_report(m).state, hal::ArmPose::Moving);
  EXPECT_EQ(arm_report(s).state, hal::ArmPose::Raised);
  EXPECT_EQ(arm_report(estimate_arm(none, none, 0.f, d)).state, hal::ArmPose::Down);
  EXPECT_EQ(arm_report(estimate_arm(none, none, 0.01f, d)).state, hal::ArmPose::Extended);
}

TEST(ArmWindow, AnArmComingIntoTheRegionIsNotASweep) {
  CellWindow w;
  w.set_capacity(8);
  Cells a;
  for (int k = 0; k < 8; ++k) a.set(static_cast<std::size_t>(k));
  for (int f = 0; f < 5; ++f) w.push(Cells{});
  for (int f = 0; f < 3; ++f) w.push(a);
  const ArmEstimate e = estimate_arm(w, CellWindow{}, 0.f, ArmDegrees{});
  EXPECT_EQ(e.raised, 1.f);
  EXPECT_EQ(e.moving_raised, 0.f);
}

namespace {

// The cue as the Cues stage runs it: the occlusion map drawn from the
// projection, then process() and report() on the published person.
struct CueRig {
  Scene scene;
  cues::CueSetup setup;
  ArmsCue cue;
  OcclusionMap occlusion;
  Track track;
  hal::Person out;

  explicit CueRig(bool gate = false) {
    setup.calib = scene.calib;
    setup.fps = 15.0;
    setup.gate_on_interest = gate;
    const auto st = cue.init(setup);
    EXPECT_TRUE(st) << st.message();
    EXPECT_TRUE(occlusion.init({320, 240}, SilhouetteConfig{}, scene.calib));
    track.id = 7;
    track.active = true;
    track.head_px = kHead;
    track.depth_m = kZ;
    track.label = 1;
  }
  void step(const Scene& s, std::uint64_t seq) {
    occlusion.clear();
    (void)occlusion.draw(1, project_person(kHead, kZ, setup.body, setup.calib), s.foreground, s.depth);
    cues::CueFrame f;
    f.sequence = seq;
    f.depth = &s.depth;
    f.foreground = &s.foreground;
    f.occlusion = &occlusion;
    cues::CuePerson p;
    p.slot = 1;
    p.track = &track;
    p.out = &out;
    cue.process(f, p);
    cue.report(1, out);
  }
};

}  // namespace

TEST(ArmsCue, ARaisedArmThenAWavingOneRaiseTheAttentionDemand) {
  CueRig rig;
  Scene down = rig.scene;
  for (std::uint64_t i = 0; i < 10; ++i) rig.step(down, i);
  EXPECT_EQ(rig.out.arms[0].state, hal::ArmPose::Down);
  EXPECT_EQ(rig.out.arms[1].state, hal::ArmPose::Down);
  const float rest = rig.out.arms_information;
  EXPECT_LT(rest, 0.05f);

  Scene raised = rig.scene;
  raised.arm(0, 25.f);
  for (std::uint64_t i = 10; i < 30; ++i) rig.step(raised, i);
  EXPECT_EQ(rig.out.arms[0].state, hal::ArmPose::Raised);
  EXPECT_EQ(rig.out.arms[1].state, hal::ArmPose::Down);
  const float one_raised = rig.out.arms_information;
  EXPECT_GT(one_raised, 0.4f);  // RAP: one static arm is Medium
  EXPECT_EQ(rig.out.attention_demand, one_raised);
  EXPECT_FALSE(rig.out.gestures_gated);

  for (std::uint64_t i = 30; i < 60; ++i) {
    Scene wave = rig.scene;
    wave.arm(0, 40.f + 30.f * static_cast<float>(std::sin(2 * M_PI * 1.5 * static_cast<double>(i) / 15.0)));
    rig.step(wave, i);
  }
  EXPECT_EQ(rig.out.arms[0].state, hal::ArmPose::Moving);
  EXPECT_GT(rig.out.arms[0].moving, 0.5f);
  EXPECT_GT(rig.out.arms_information, one_raised);  // RAM ranks a moving arm above a static one

  rig.cue.start(1);  // a new track in the slot forgets it all
  rig.cue.report(1, rig.out);
  EXPECT_EQ(rig.out.arms[0].state, hal::ArmPose::Down);
  EXPECT_EQ(rig.out.arms_information, 0.f);
}

TEST(ArmsCue, GatingOnInterestZeroesTheAttentionDemandOnly) {
  CueRig rig(true);
  Scene raised = rig.scene;
  raised.arm(1, 25.f);
  rig.out.interest = 0.3f;  // below High
  for (std::uint64_t i = 0; i < 10; ++i) rig.step(raised, i);
  EXPECT_TRUE(rig.out.gestures_gated);
  EXPECT_EQ(rig.out.attention_demand, 0.f);
  EXPECT_EQ(rig.out.arms[1].state, hal::ArmPose::Raised);  // still reported
  EXPECT_GT(rig.out.arms_information, 0.4f);               // chapter 5 never gates
  rig.out.interest = 0.8f;
  rig.step(raised, 10);
  EXPECT_FALSE(rig.out.gestures_gated);
  EXPECT_EQ(rig.out.attention_demand, rig.out.arms_information);
}

TEST(ArmsCue, NoAllocationPerFrame) {
  CueRig rig;
  Scene raised = rig.scene;
  raised.arm(0, 25.f);
  rig.step(raised, 0);
  rapport::realtime::AllocationScope scope;
  for (std::uint64_t i = 1; i < 20; ++i) rig.step(raised, i);
  EXPECT_EQ(scope.count(), 0u);
}
