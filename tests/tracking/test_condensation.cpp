// The probabilistic tracker (thesis Sec. 3.1) on synthetic sequences with
// known heads: truth depth stands in for stereo, so the errors measured are
// the tracker's own. Same frame protocol as the FLPF tests, plus begin_frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <opencv2/imgproc.hpp>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/perception/people/occlusion_map.hpp"
#include "rapport/perception/people/person_tests.hpp"
#include "rapport/perception/tracking/condensation.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "tracking_frames.hpp"

using namespace rapport;
using namespace rapport::perception;

namespace {

#ifdef RAPPORT_SANITIZER
constexpr int kScale = 3;  // fewer frames under the sanitizers
#else
constexpr int kScale = 1;
#endif

// Sideways at 0.8 m/s, 3 m away: right for 2 s, a half-second turn
// (decelerating and accelerating at 1.6 m/s^2), then back left.
const char* kSideways = R"([scenario]
fps = 15.0
duration_s = 5.0
loop = false
seed = 3
[faces]
source = "procedural"
[[person]]
id = 1
skin_tone = 1
head_height_m = 1.6
shirt_color = [180, 60, 140]
path = [[0.0, -1.0, 3.0], [2.0, 0.6, 3.0], [2.5, 0.8, 3.0], [3.0, 0.6, 3.0], [5.0, -1.0, 3.0]]
)";

// As kSideways, but the turn at 2.5 s is instantaneous.
const char* kAbruptTurn = R"([scenario]
fps = 15.0
duration_s = 5.0
loop = false
seed = 3
[faces]
source = "procedural"
[[person]]
id = 1
skin_tone = 1
head_height_m = 1.6
shirt_color = [180, 60, 140]
path = [[0.0, -1.0, 3.0], [2.5, 1.0, 3.0], [5.0, -1.0, 3.0]]
)";

using rapport::test::kPassing;
using rapport::test::kWalk;
using rapport::test::Sequence;

float dist(cv::Point2f a, cv::Point2f b) { return static_cast<float>(cv::norm(a - b)); }
cv::Point3f truth_head(const hal::PersonTruth& p) { return {p.head_m[0], p.head_m[1], p.head_m[2]}; }

bool start_on(CondensationTracker& t, Track& track, const Sequence& s, int id, std::uint8_t label,
              const OcclusionMap* occ = nullptr) {
  const hal::PersonTruth* p = s.person(id);
  if (!p) return false;
  track.id = id;
  track.label = label;
  t.begin_frame(s.inputs(occ));
  t.start(track, test::detector_box(*p, s.calib), face_depth(p->face_rect, s.frame.truth.depth_m), s.inputs(occ));
  return track.active;
}

}  // namespace

TEST(Condensation, ConfigValidation) {
  CondensationConfig c;
  EXPECT_TRUE(c.validate());
  auto bad = [](auto edit) {
    CondensationConfig k;
    edit(k);
    return !k.validate();
  };
  EXPECT_TRUE(bad([](CondensationConfig& k) { k.particles = 0; }));
  EXPECT_TRUE(bad([](CondensationConfig& k) { k.particles = CondensationConfig::kMaxParticles + 1; }));
  EXPECT_TRUE(bad([](CondensationConfig& k) { k.sigma_c = 0.f; }));
  EXPECT_TRUE(bad([](CondensationConfig& k) { k.sigma_z_m = -0.1f; }));
  EXPECT_TRUE(bad([](CondensationConfig& k) { k.sigma_g = NAN; }));
  EXPECT_TRUE(bad([](CondensationConfig& k) { k.frame_interval_s = 0.f; }));
  EXPECT_TRUE(bad([](CondensationConfig& k) { k.sigma_vel_mps = -1.f; }));
  EXPECT_TRUE(bad([](CondensationConfig& k) { k.border_samples = 4; }));
  EXPECT_TRUE(bad([](CondensationConfig& k) { k.reseed_fraction = 1.5f; }));
  EXPECT_TRUE(bad([](CondensationConfig& k) { k.early_stop_head = 1.f; }));
  EXPECT_TRUE(bad([](CondensationConfig& k) { k.bins.n_h = 0; }));
  EXPECT_TRUE(bad([](CondensationConfig& k) { k.body.head_width_m = 0.f; }));
  CondensationTracker t;
  const hal::StereoCalibration calib = hal::StereoCalibration::ideal({320, 240}, 400.0, 0.12);
  c.particles = 0;
  EXPECT_FALSE(t.init(c, calib));
  hal::StereoCalibration no_size = calib;
  no_size.image_size = {0, 0};
  EXPECT_FALSE(t.init({}, no_size));
  EXPECT_TRUE(t.init({}, calib));
}

// Each cue peaks at the person: colour, depth and the head outline are all
// better at the true head than 15 cm aside; a hypothesis 40 cm above (on the
// wall) is stopped early by its head colour.
TEST(Condensation, CuesPeakAtThePerson) {
  Sequence s(kWalk);
  ASSERT_TRUE(s.error.empty()) << s.error;
  CondensationTracker t;
  ASSERT_TRUE(t.init({}, s.calib));
  ASSERT_TRUE(s.render(90));  // ~3.1 m
  Track track;
  ASSERT_TRUE(start_on(t, track, s, 1, 1));
  const cv::Point3f h = truth_head(*s.person(1));
  const CondensationObservation at = t.observe(track, s.inputs(), h);
  const CondensationObservation aside = t.observe(track, s.inputs(), h + cv::Point3f(0.15f, 0.f, 0.f));
  const CondensationObservation deeper = t.observe(track, s.inputs(), h + cv::Point3f(0.f, 0.f, 0.4f));
  const CondensationObservation above = t.observe(track, s.inputs(), h + cv::Point3f(0.f, -0.4f, 0.f));
  std::printf("at: rho %.2f/%.2f mu_z %.2f (face %.2f) fitting %.2f w %.3g | aside: rho %.2f fitting %.2f w %.3g | "
              "40 cm deeper: w %.3g | above: rho %.2f\n",
              static_cast<double>(at.head_rho), static_cast<double>(at.torso_rho), static_cast<double>(at.head_mu_z_m),
              static_cast<double>(at.face_depth_m), static_cast<double>(at.fitting), static_cast<double>(at.weight),
              static_cast<double>(aside.head_rho), static_cast<double>(aside.fitting),
              static_cast<double>(aside.weight), static_cast<double>(deeper.weight),
              static_cast<double>(above.head_rho));
  EXPECT_GT(at.head_rho, 0.9f);
  EXPECT_GT(at.head_rho, aside.head_rho);
  EXPECT_LT(at.fitting, aside.fitting);
  EXPECT_LT(at.fitting, 0.6f);
  EXPECT_NEAR(at.head_mu_z_m, at.surface_depth_m, 0.03f);
  EXPECT_GT(at.weight, 10.f * aside.weight);
  EXPECT_GT(at.head_term, 4.f * deeper.head_term);  // the depth term alone tells them apart
  EXPECT_LT(at.weight, 1.f);
  // With no stereo confidence the depth term drops out (Sec. 3.1: colour and
  // gradient only): the head term is exp(-(1 - rho) / 2 sigma_c^2).
  const CondensationObservation blind = t.observe(track, s.inputs(), h + cv::Point3f(0.f, 0.f, 0.4f), 0.f, 0.f);
  EXPECT_NEAR(blind.head_term, std::exp(-0.5f * (1.f - blind.head_rho) / (0.2f * 0.2f)), 1e-5f);
  EXPECT_GT(blind.head_term, deeper.head_term);
  EXPECT_LT(above.head_rho, 0.6f);
}

// ~150 frames walking towards the camera (4.4 m -> 0.8 m), without
// detections and with the truth faces as detections (re-seeding).
TEST(Condensation, FollowsOnePersonWalking) {
  Sequence s(kWalk);
  ASSERT_TRUE(s.error.empty()) << s.error;
  CondensationTracker blind, assisted;
  ASSERT_TRUE(blind.init({}, s.calib));
  ASSERT_TRUE(assisted.init({}, s.calib));
  constexpr int kStart = 45;
  const int frames = 150 / kScale;
  ASSERT_TRUE(s.render(kStart));
  Track a, b;
  ASSERT_TRUE(start_on(blind, a, s, 1, 1));
  ASSERT_TRUE(start_on(assisted, b, s, 1, 1));
  double se_a = 0, se_b = 0, max_a = 0, max_b = 0, se_z = 0, sum_vz = 0;
  int n = 0, lost = 0, n_vz = 0;
  for (int i = 1; i <= frames; ++i) {
    ASSERT_TRUE(s.render(static_cast<std::uint64_t>(kStart + i)));
    const hal::PersonTruth* p = s.person(1);
    ASSERT_TRUE(p && p->in_view);
    blind.begin_frame(s.inputs());
    assisted.begin_frame(s.inputs());
    const StepResult ra = blind.step(a, s.inputs(), {});
    const cv::Rect faces[] = {test::detector_box(*p, s.calib)};
    const StepResult rb = assisted.step(b, s.inputs(), faces);
    ASSERT_TRUE(ra.valid && rb.valid);
    EXPECT_EQ(ra.evaluated, 50);
    lost += ra.lost;
    const double ea = dist(a.head_px, p->head_px), eb = dist(b.head_px, p->head_px);
    se_a += ea * ea;
    se_b += eb * eb;
    max_a = std::max(max_a, ea);
    max_b = std::max(max_b, eb);
    if (i >= 10 && i <= 120) {
      sum_vz += static_cast<double>(a.velocity_mps.z);
      ++n_vz;
    }
    const double ez = static_cast<double>(a.position_m.z - p->head_m[2]);
    se_z += ez * ez;
    ++n;
  }
  const double rmse_a = std::sqrt(se_a / n), rmse_b = std::sqrt(se_b / n);
  std::printf("walk %d frames: no detections RMSE %.2f px (max %.1f, lost %d, depth RMSE %.3f m, mean vz %.2f "
              "m/s, truth -0.36); with detections RMSE %.2f px (max %.1f)\n",
              n, rmse_a, max_a, lost, std::sqrt(se_z / n), sum_vz / std::max(1, n_vz), rmse_b, max_b);
  // Measured 2.2 px (max 8.6) blind, 2.6 px (max 10.5) with detections,
  // depth RMSE 0.026 m: the worst frames are the last, at 0.7-0.8 m.
  EXPECT_LT(rmse_a, 6.0);
  EXPECT_LT(rmse_b, 6.0);
  EXPECT_LT(max_a, 25.0);
  EXPECT_EQ(lost, 0);
  EXPECT_LT(std::sqrt(se_z / n), 0.06);
  // Walking in at 0.36 m/s until frame 135 (12 s), then standing.
  // Measured -0.08 to -0.16 (detector-box starts vs truth-rect starts):
  // velocity_decay costs the estimate most of its magnitude; the sign holds.
  // The sanitizers' 50 frames are too few for the decayed velocity to build up.
  if (kScale == 1) {
    EXPECT_LT(sum_vz / std::max(1, n_vz), -0.04);
  }
}

// Sideways at 0.8 m/s: the velocity estimate follows the truth's sign on each
// leg, once the set has had a few frames to learn it.
TEST(Condensation, VelocityFollowsSidewaysWalk) {
  for (const char* toml : {kSideways, kAbruptTurn}) {
    const char* name = toml == kSideways ? "smooth turn" : "abrupt turn";
    Sequence s(toml);
    ASSERT_TRUE(s.error.empty()) << s.error;
    CondensationTracker t;
    ASSERT_TRUE(t.init({}, s.calib));
    ASSERT_TRUE(s.render(0));
    Track track;
    ASSERT_TRUE(start_on(t, track, s, 1, 1));
    cv::Point3f last = truth_head(*s.person(1));
    int agree = 0, counted = 0;
    double se = 0, worst = 0, sum_vx[2] = {0, 0};
    int legs[2] = {0, 0};
    for (int i = 1; i < 75; ++i) {
      ASSERT_TRUE(s.render(static_cast<std::uint64_t>(i)));
      const hal::PersonTruth* p = s.person(1);
      ASSERT_TRUE(p && p->in_view);
      t.begin_frame(s.inputs());
      ASSERT_TRUE(t.step(track, s.inputs(), {}).valid);
      const cv::Point3f now = truth_head(*p);
      const float truth_vx = (now.x - last.x) * 15.f;
      last = now;
      const double e = dist(track.head_px, p->head_px);
      se += e * e;
      worst = std::max(worst, e);
      // Skip the 8 frames after the start and the turn (frames 30-45).
      if ((i > 8 && i < 30) || i > 45) {
        ++counted;
        agree += (track.velocity_mps.x > 0.f) == (truth_vx > 0.f);
        sum_vx[i > 40] += static_cast<double>(track.velocity_mps.x);
        ++legs[i > 40];
      }
    }
    const double mean_r = sum_vx[0] / legs[0], mean_l = sum_vx[1] / legs[1];
    std::printf("sideways, %s: vx sign right in %d/%d frames, mean vx %.2f m/s going right, %.2f going left "
                "(truth +-0.8); head RMSE %.2f px (max %.1f)\n",
                name, agree, counted, mean_r, mean_l, std::sqrt(se / 74), worst);
    // Measured: signs 48/50 and 44/50; means +0.42/-0.16 and +0.42/-0.07
    // (velocity_decay shrinks them); worst 6.7 and 7.2 px.
    EXPECT_GE(agree, counted * 85 / 100) << name;
    EXPECT_GT(mean_r, 0.2) << name;
    EXPECT_LT(mean_l, -0.05) << name;
    EXPECT_LT(worst, 10.0) << name;
  }
}

// Two people pass at 2 m and 3 m; the pipeline's order per frame: begin the
// frame, clear the map, nearest first step and draw.
TEST(Condensation, TwoPeoplePassingKeepTheirTracks) {
  Sequence s(kPassing);
  ASSERT_TRUE(s.error.empty()) << s.error;
  CondensationTracker t;
  ASSERT_TRUE(t.init({}, s.calib));
  OcclusionMap occ;
  ASSERT_TRUE(occ.init(s.calib.image_size, SilhouetteConfig{}, s.calib));
  ASSERT_TRUE(s.render(0));
  Track tracks[2];
  ASSERT_TRUE(start_on(t, tracks[0], s, 1, 1));
  ASSERT_TRUE(start_on(t, tracks[1], s, 2, 2));
  double worst[2] = {0, 0}, se[2] = {0, 0};
  float min_visible = 1.f;
  const int frames = 100;
  for (int i = 1; i <= frames; ++i) {
    ASSERT_TRUE(s.render(static_cast<std::uint64_t>(i)));
    t.begin_frame(s.inputs(&occ));
    occ.clear();
    const int first = tracks[0].depth_m <= tracks[1].depth_m ? 0 : 1;
    for (int k : {first, 1 - first}) {
      Track& tr = tracks[k];
      const StepResult r = t.step(tr, s.inputs(&occ), {});
      ASSERT_TRUE(r.valid);
      occ.draw(tr.label, project_person(tr.head_px, tr.depth_m, t.config().body, s.calib), s.foreground,
               s.frame.truth.depth_m);
    }
    for (int k = 0; k < 2; ++k) {
      const hal::PersonTruth* p = s.person(k + 1);
      ASSERT_TRUE(p);
      if (k == 1) min_visible = std::min(min_visible, p->visible_fraction);
      const double e = dist(tracks[k].head_px, p->head_px);
      worst[k] = std::max(worst[k], e);
      se[k] += e * e;
      EXPECT_LT(e, 12.0) << "track " << k + 1 << " frame " << i;  // measured max 5.8 near, 2.9 far
      const hal::PersonTruth* other = s.person(2 - k);
      ASSERT_TRUE(other);
      EXPECT_LT(e, dist(tracks[k].head_px, other->head_px)) << "track " << k + 1 << " frame " << i;
    }
  }
  std::printf("passing: near RMSE %.2f px (max %.1f), far RMSE %.2f px (max %.1f); far visible down to %.2f\n",
              std::sqrt(se[0] / frames), worst[0], std::sqrt(se[1] / frames), worst[1],
              static_cast<double>(min_visible));
  EXPECT_LT(min_visible, 0.8f);  // the scenario does occlude
}

TEST(Condensation, BudgetLimitsTheParticles) {
  Sequence s(kWalk);
  ASSERT_TRUE(s.error.empty()) << s.error;
  CondensationTracker t;
  ASSERT_TRUE(t.init({}, s.calib));
  ASSERT_TRUE(s.render(60));
  Track track;
  ASSERT_TRUE(start_on(t, track, s, 1, 1));
  double worst = 0;
  for (int i = 61; i < 76; ++i) {
    ASSERT_TRUE(s.render(static_cast<std::uint64_t>(i)));
    t.begin_frame(s.inputs());
    const StepResult r = t.step(track, s.inputs(), {}, 10);
    EXPECT_TRUE(r.valid);
    EXPECT_EQ(r.evaluated, 10);
    EXPECT_FALSE(r.lost);
    worst = std::max(worst, static_cast<double>(dist(track.head_px, s.person(1)->head_px)));
  }
  std::printf("10 particles: worst error %.1f px over 15 frames\n", worst);
  EXPECT_LT(worst, 12.0);                                    // measured 6.3
  EXPECT_EQ(t.particles(1).size(), 50u);                     // the set stays full: resampled from the 10
  EXPECT_EQ(t.step(track, s.inputs(), {}, 0).evaluated, 1);  // clamped up
  EXPECT_EQ(t.step(track, s.inputs(), {}, 1000).evaluated, 50);
}

TEST(Condensation, StepDoesNotAllocate) {
  Sequence s(kWalk);
  ASSERT_TRUE(s.error.empty()) << s.error;
  CondensationTracker t;
  ASSERT_TRUE(t.init({}, s.calib));
  OcclusionMap occ;
  ASSERT_TRUE(occ.init(s.calib.image_size, SilhouetteConfig{}, s.calib));
  ASSERT_TRUE(s.render(100));
  Track track;
  ASSERT_TRUE(start_on(t, track, s, 1, 1, &occ));
  std::uint64_t allocs = 0;
  for (int i = 101; i < 111; ++i) {
    ASSERT_TRUE(s.render(static_cast<std::uint64_t>(i)));
    const cv::Rect faces[] = {test::detector_box(*s.person(1), s.calib)};
    realtime::AllocationScope scope;
    t.begin_frame(s.inputs(&occ));
    occ.clear();
    (void)t.step(track, s.inputs(&occ), i % 2 ? std::span<const cv::Rect>(faces) : std::span<const cv::Rect>());
    allocs += scope.count();
  }
  EXPECT_EQ(allocs, 0u);
}

// Same seed, same frames: the same track; another seed: other particles.
TEST(Condensation, DeterministicForASeed) {
  Sequence s(kWalk);
  ASSERT_TRUE(s.error.empty()) << s.error;
  CondensationConfig other;
  other.seed = 7;
  CondensationTracker t1, t2, t3;
  ASSERT_TRUE(t1.init({}, s.calib));
  ASSERT_TRUE(t2.init({}, s.calib));
  ASSERT_TRUE(t3.init(other, s.calib));
  ASSERT_TRUE(s.render(60));
  Track a, b, c;
  ASSERT_TRUE(start_on(t1, a, s, 1, 1));
  ASSERT_TRUE(start_on(t2, b, s, 1, 1));
  ASSERT_TRUE(start_on(t3, c, s, 1, 1));
  for (int i = 61; i < 66; ++i) {
    ASSERT_TRUE(s.render(static_cast<std::uint64_t>(i)));
    for (CondensationTracker* t : {&t1, &t2, &t3}) t->begin_frame(s.inputs());
    (void)t1.step(a, s.inputs(), {});
    (void)t2.step(b, s.inputs(), {});
    (void)t3.step(c, s.inputs(), {});
  }
  EXPECT_EQ(a.head_px, b.head_px);
  EXPECT_EQ(a.velocity_mps, b.velocity_mps);
  EXPECT_NE(a.head_px, c.head_px);
}

TEST(Condensation, BadInputsGiveADefinedResult) {
  Sequence s(kWalk);
  ASSERT_TRUE(s.error.empty()) << s.error;
  CondensationTracker t;
  Track track;
  ASSERT_TRUE(s.render(60));
  track.label = 1;
  // Not initialised: nothing starts, nothing steps.
  t.begin_frame(s.inputs());
  t.start(track, s.person(1)->face_rect, 3.f, s.inputs());
  EXPECT_FALSE(track.active);
  EXPECT_FALSE(t.step(track, s.inputs(), {}).valid);
  ASSERT_TRUE(t.init({}, s.calib));
  t.start(track, s.person(1)->face_rect, NAN, s.inputs());
  EXPECT_FALSE(track.active);
  t.start(track, cv::Rect(), 3.f, s.inputs());
  EXPECT_FALSE(track.active);
  // Labels outside 1..8 own no particle set.
  for (std::uint8_t label : {std::uint8_t{0}, std::uint8_t{9}}) {
    Track other;
    EXPECT_FALSE(start_on(t, other, s, 1, label));
    other.active = true;
    other.depth_m = 3.f;
    EXPECT_FALSE(t.step(other, s.inputs(), {}).valid);
  }
  ASSERT_TRUE(start_on(t, track, s, 1, 1));
  const Track before = track;
  const cv::Mat empty, small(120, 160, CV_8UC1, cv::Scalar(0));
  OcclusionMap small_map;
  ASSERT_TRUE(small_map.init({160, 120}, SilhouetteConfig{}, hal::StereoCalibration::ideal({160, 120}, 200.0, 0.12)));
  const FrameInputs ok = s.inputs();
  FrameInputs cases[5] = {{}, ok, ok, ok, ok};
  cases[1].bins = &small;
  cases[2].depth = &small;
  cases[3].depth = &empty;
  cases[4].occlusion = &small_map;
  for (const FrameInputs& in : cases) {
    const StepResult r = t.step(track, in, {});
    EXPECT_FALSE(r.valid);
    EXPECT_EQ(r.evaluated, 0);
    EXPECT_EQ(track.head_px, before.head_px);
    EXPECT_EQ(track.age_frames, before.age_frames);
  }
  // A grey image of the wrong size only turns the gradient cue off.
  FrameInputs no_gray = ok;
  no_gray.gray = &small;
  t.begin_frame(no_gray);
  EXPECT_TRUE(t.step(track, no_gray, {}).valid);
  EXPECT_EQ(t.observe(track, no_gray, track.position_m).gradient_term, 1.f);
  // A frame of one colour the models lack: every particle stops early, the
  // track keeps its state and counts a lost frame.
  int unused = 0;
  for (int k = 0; k < track.head_model.count; ++k)
    if (track.head_model.bin[static_cast<std::size_t>(k)] == 0.f &&
        track.torso_model.bin[static_cast<std::size_t>(k)] == 0.f)
      unused = k;
  const cv::Mat one_bin(s.calib.image_size, CV_8UC1, cv::Scalar(unused));
  FrameInputs blank = ok;
  blank.bins = &one_bin;
  const Track kept = track;
  const StepResult r = t.step(track, blank, {});
  EXPECT_TRUE(r.valid);
  EXPECT_TRUE(r.lost);
  EXPECT_EQ(track.lost_frames, kept.lost_frames) << "frames without support are the life cycle's count";
  EXPECT_EQ(track.head_px, kept.head_px);
  // Faces far outside the image and a degenerate one do not matter.
  const cv::Rect odd[] = {cv::Rect(-500, -500, 10, 10), cv::Rect(5000, 10, 0, 0), cv::Rect(150, 100, 1, 1)};
  EXPECT_TRUE(t.step(track, s.inputs(), odd).valid);
}
