// The fuzzy-logic particle filter (thesis Sec. 3.2.1, Fig. 3.8) on synthetic
// sequences with known head positions: truth depth and a truth foreground
// stand in for stereo and background subtraction, so the errors measured are
// the tracker's own.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"
#include "rapport/perception/people/occlusion_map.hpp"
#include "rapport/perception/people/person_tests.hpp"
#include "rapport/perception/tracking/flpf.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "tracking_frames.hpp"

using namespace rapport;
using namespace rapport::perception;
using rapport::test::kPassing;
using rapport::test::kWalk;
using rapport::test::Sequence;

namespace {

fuzzy::Engine load(const char* name) {
  auto e = fuzzy::load_fcl(std::string(RAPPORT_SOURCE_DIR "/config/fuzzy/") + name + ".fcl");
  EXPECT_TRUE(e) << e.message();
  return std::move(e).value();
}

Status init_tracker(FlpfTracker& t, const hal::StereoCalibration& calib, FlpfConfig cfg = {}) {
  return t.init(cfg, calib, {load("FSRI"), load("FSFI"), load("FSC"), load("FSPPDI"), load("FSTI")});
}

float dist(cv::Point2f a, cv::Point2f b) { return static_cast<float>(cv::norm(a - b)); }

// Starts a track on the truth face of person `id` in the current frame.
bool start_on(FlpfTracker& t, Track& track, const Sequence& s, int id, std::uint8_t label,
              const OcclusionMap* occ = nullptr) {
  const hal::PersonTruth* p = s.person(id);
  if (!p) return false;
  track.id = id;
  track.label = label;
  const float z = face_depth(p->face_rect, s.frame.truth.depth_m);
  t.start(track, test::detector_box(*p, s.calib), z, s.inputs(occ));
  return track.active;
}

}  // namespace

TEST(Flpf, ConfigValidation) {
  FlpfConfig c;
  EXPECT_TRUE(c.validate());
  c.particles = 0;
  EXPECT_FALSE(c.validate());
  c = {};
  c.particles = FlpfConfig::kMaxParticles + 1;
  EXPECT_FALSE(c.validate());
  c = {};
  c.sigma_px = 0.f;
  EXPECT_FALSE(c.validate());
  c = {};
  c.gamma = 1.5f;
  EXPECT_FALSE(c.validate());
}

TEST(Flpf, InitRejectsSwappedEngines) {
  FlpfTracker t;
  const hal::StereoCalibration calib = hal::StereoCalibration::ideal({320, 240}, 400.0, 0.12);
  Status s = t.init({}, calib, {load("FSFI"), load("FSRI"), load("FSC"), load("FSPPDI"), load("FSTI")});
  EXPECT_FALSE(s);
  EXPECT_TRUE(init_tracker(t, calib));
}

// The weight peaks at the person: the truth head outweighs a hypothesis a
// head-width aside, and one on the background weighs almost nothing.
TEST(Flpf, WeightPeaksAtThePerson) {
  Sequence s(kWalk);
  ASSERT_TRUE(s.error.empty()) << s.error;
  FlpfTracker t;
  ASSERT_TRUE(init_tracker(t, s.calib));
  ASSERT_TRUE(s.render(90));  // ~3.1 m
  Track track;
  ASSERT_TRUE(start_on(t, track, s, 1, 1));
  const cv::Point2f h = s.person(1)->head_px;
  const ParticleObservation at = t.observe(track, s.inputs(), h, {});
  const ParticleObservation near = t.observe(track, s.inputs(), h + cv::Point2f(15.f, 0.f), {});
  const ParticleObservation off = t.observe(track, s.inputs(), h + cv::Point2f(0.f, -60.f), {});
  std::printf("weights: at %.3f (fsc %.2f ppdi %.2f fsti %.2f)  +15px %.3f  60px above %.3f\n",
              static_cast<double>(at.weight), static_cast<double>(at.fsc), static_cast<double>(at.fsppdi),
              static_cast<double>(at.fsti), static_cast<double>(near.weight), static_cast<double>(off.weight));
  EXPECT_GT(at.weight, 0.5f);
  EXPECT_GT(at.weight, near.weight);
  EXPECT_LT(off.weight, 0.1f);
  EXPECT_NEAR(at.depth_m, track.depth_m, 0.05f);
}

// ~150 frames walking towards the camera (4.4 m -> 0.8 m): without
// detections the particles alone follow the head; with the truth face boxes
// as detections the short-cut takes most frames and the error drops.
TEST(Flpf, FollowsOnePersonWalking) {
  Sequence s(kWalk);
  ASSERT_TRUE(s.error.empty()) << s.error;
  FlpfTracker blind, assisted;
  ASSERT_TRUE(init_tracker(blind, s.calib));
  ASSERT_TRUE(init_tracker(assisted, s.calib));
  constexpr int kStart = 45, kFrames = 150;
  ASSERT_TRUE(s.render(kStart));
  Track a, b;
  ASSERT_TRUE(start_on(blind, a, s, 1, 1));
  ASSERT_TRUE(start_on(assisted, b, s, 1, 1));
  double se_a = 0, se_b = 0, max_a = 0, step_us = 0;
  int n = 0, shortcuts = 0, lost = 0;
  for (int i = 1; i <= kFrames; ++i) {
    ASSERT_TRUE(s.render(kStart + i));
    const hal::PersonTruth* p = s.person(1);
    ASSERT_TRUE(p && p->in_view);
    const auto t0 = std::chrono::steady_clock::now();
    const StepResult ra = blind.step(a, s.inputs(), {});
    step_us += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    const cv::Rect faces[] = {test::detector_box(*p, s.calib)};
    const StepResult rb = assisted.step(b, s.inputs(), faces);
    ASSERT_TRUE(ra.valid && rb.valid);
    EXPECT_EQ(ra.evaluated, 50);
    lost += ra.lost;
    shortcuts += rb.shortcut;
    const double ea = static_cast<double>(dist(a.head_px, p->head_px)),
                 eb = static_cast<double>(dist(b.head_px, p->head_px));
    se_a += ea * ea;
    se_b += eb * eb;
    max_a = std::max(max_a, ea);
    if (std::getenv("FLPF_DEBUG") && i % 5 == 0) {
      const ParticleObservation o = blind.observe(a, s.inputs(), p->head_px, {});
      std::printf(
          "%3d err %.1f (%.1f,%.1f) truth (%.1f,%.1f) z %.2f/%.2f best %.3f mean %.3f | truth w %.3f fsri %.2f fsfi %.2f fsc %.2f fsti %.2f rho %.2f/%.2f\n",
          i, ea, static_cast<double>(a.head_px.x - p->head_px.x), static_cast<double>(a.head_px.y - p->head_px.y),
          static_cast<double>(p->head_px.x), static_cast<double>(p->head_px.y), static_cast<double>(a.depth_m),
          static_cast<double>(p->distance_m), static_cast<double>(ra.best_weight), static_cast<double>(ra.mean_weight),
          static_cast<double>(o.weight), static_cast<double>(o.fsri), static_cast<double>(o.fsfi),
          static_cast<double>(o.fsc), static_cast<double>(o.fsti), static_cast<double>(o.head_rho),
          static_cast<double>(o.torso_rho));
    }
    ++n;
  }
  const double rmse_a = std::sqrt(se_a / n), rmse_b = std::sqrt(se_b / n);
  std::printf("walk %d frames: no detections RMSE %.2f px (max %.1f, lost %d); with detections RMSE %.2f px, "
              "short-cut %d/%d; %.0f us per 50-particle step\n",
              n, rmse_a, max_a, lost, rmse_b, shortcuts, n, step_us / n);
  // Measured 11.5 px (max 25.6): the error grows as the person nears and the
  // head climbs the image faster than the cloud follows; see flpf.hpp.
  EXPECT_LT(rmse_a, 15.0);
  EXPECT_LT(rmse_b, rmse_a);
  EXPECT_GT(shortcuts, n / 2);
  EXPECT_NEAR(a.depth_m, s.person(1)->distance_m - 0.11f, 0.3f);
}

// Two people with different shirts pass each other at 2 m and 3 m. The
// pipeline's order per frame: clear the map, then nearest first, step and
// draw. Each track must stay on its own person.
TEST(Flpf, TwoPeoplePassingKeepTheirTracks) {
  Sequence s(kPassing);
  ASSERT_TRUE(s.error.empty()) << s.error;
  FlpfTracker t;
  ASSERT_TRUE(init_tracker(t, s.calib));
  OcclusionMap occ;
  ASSERT_TRUE(occ.init(s.calib.image_size, SilhouetteConfig{}, s.calib));
  ASSERT_TRUE(s.render(0));
  Track tracks[2];
  ASSERT_TRUE(start_on(t, tracks[0], s, 1, 1));
  ASSERT_TRUE(start_on(t, tracks[1], s, 2, 2));
  double worst[2] = {0, 0}, se[2] = {0, 0};
  float min_visible = 1.f;
  for (int i = 1; i <= 100; ++i) {
    ASSERT_TRUE(s.render(static_cast<std::uint64_t>(i)));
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
      const double e = static_cast<double>(dist(tracks[k].head_px, p->head_px));
      worst[k] = std::max(worst[k], e);
      se[k] += e * e;
      // 20 px while at least half the person shows; while mostly hidden the
      // estimate may sag (measured max 20.7 px at 38% visible) but must stay
      // on its own person.
      EXPECT_LT(e, p->visible_fraction >= 0.5f ? 20.0 : 25.0) << "track " << k + 1 << " frame " << i;
      const hal::PersonTruth* other = s.person(2 - k);
      ASSERT_TRUE(other);
      EXPECT_LT(e, dist(tracks[k].head_px, other->head_px)) << "track " << k + 1 << " frame " << i;
    }
  }
  std::printf("passing: near RMSE %.2f px (max %.1f), far RMSE %.2f px (max %.1f); far visible down to %.2f\n",
              std::sqrt(se[0] / 100), worst[0], std::sqrt(se[1] / 100), worst[1], static_cast<double>(min_visible));
  EXPECT_LT(min_visible, 0.8f);  // the scenario does occlude
}

// A face detected beside the track but on the wall behind it (someone
// else's, farther away) changes nothing: it is neither the short-cut nor the
// face FSFI measures a particle's distance to. Two trackers with one seed,
// one shown that face and one shown none, make the same steps to the bit.
TEST(Flpf, AFaceAtAnotherDepthChangesNothing) {
  Sequence s(kWalk);
  ASSERT_TRUE(s.error.empty()) << s.error;
  FlpfTracker shown, unshown;
  ASSERT_TRUE(init_tracker(shown, s.calib));
  ASSERT_TRUE(init_tracker(unshown, s.calib));
  constexpr int kStart = 60;  // ~3.5 m, walking towards the camera
  ASSERT_TRUE(s.render(kStart));
  Track a, b;
  ASSERT_TRUE(start_on(shown, a, s, 1, 1));
  ASSERT_TRUE(start_on(unshown, b, s, 1, 1));
  for (int i = 1; i <= 20; ++i) {
    ASSERT_TRUE(s.render(kStart + i));
    const hal::PersonTruth* p = s.person(1);
    ASSERT_TRUE(p && p->in_view);
    // A face width aside: within the cloud's spread and FSFI's reach, but on
    // the wall.
    cv::Rect other = test::detector_box(*p, s.calib);
    other.x += other.width;
    ASSERT_GT(face_depth(other, s.frame.truth.depth_m), p->distance_m + 1.f) << "the face must be on the wall";
    const cv::Rect faces[] = {other};
    const StepResult ra = shown.step(a, s.inputs(), faces);
    const StepResult rb = unshown.step(b, s.inputs(), {});
    ASSERT_TRUE(ra.valid && rb.valid);
    EXPECT_FALSE(ra.shortcut) << "frame " << i;
    EXPECT_EQ(a.head_px, b.head_px) << "frame " << i;
    EXPECT_EQ(ra.best_weight, rb.best_weight) << "frame " << i;
  }
  EXPECT_LT(dist(a.head_px, s.person(1)->head_px), 10.f);
}

// A new person is drawn into the occlusion map by the detector, under its
// own label, before their track starts: those pixels are the track's, so its
// colour models are the same as on a map nobody drew in, not learnt from the
// few pixels around the silhouette.
TEST(Flpf, ATrackStartsWithTheModelsOfThePixelsTheDetectorDrew) {
  Sequence s(kWalk);
  ASSERT_TRUE(s.error.empty()) << s.error;
  FlpfTracker t;
  ASSERT_TRUE(init_tracker(t, s.calib));
  ASSERT_TRUE(s.render(90));
  const hal::PersonTruth* p = s.person(1);
  ASSERT_TRUE(p);
  const cv::Rect box = test::detector_box(*p, s.calib);
  const float z = face_depth(box, s.frame.truth.depth_m);
  OcclusionMap occ;
  ASSERT_TRUE(occ.init(s.calib.image_size, SilhouetteConfig{}, s.calib));
  Track clear, drawn;
  clear.label = drawn.label = 1;
  t.start(clear, box, z, s.inputs(&occ));
  ASSERT_TRUE(clear.active);
  constexpr std::uint8_t kDetectorsLabel = 9;
  const auto silhouette = occ.draw(kDetectorsLabel, project_person(clear.head_px, z, t.config().body, s.calib),
                                   s.foreground, s.frame.truth.depth_m);
  ASSERT_GT(silhouette.pixels, 100);
  t.start(drawn, box, z, s.inputs(&occ), kDetectorsLabel);
  ASSERT_TRUE(drawn.active);
  EXPECT_GT(drawn.torso_model.bhattacharyya(clear.torso_model), 0.999f);
  EXPECT_GT(drawn.head_model.bhattacharyya(clear.head_model), 0.999f);
}

TEST(Flpf, BudgetLimitsTheParticles) {
  Sequence s(kWalk);
  ASSERT_TRUE(s.error.empty()) << s.error;
  FlpfTracker t;
  ASSERT_TRUE(init_tracker(t, s.calib));
  ASSERT_TRUE(s.render(60));
  Track track;
  ASSERT_TRUE(start_on(t, track, s, 1, 1));
  for (int i = 61; i < 66; ++i) {
    ASSERT_TRUE(s.render(static_cast<std::uint64_t>(i)));
    const StepResult r = t.step(track, s.inputs(), {}, 10);
    EXPECT_TRUE(r.valid);
    EXPECT_EQ(r.evaluated, 10);
    EXPECT_EQ(t.particles().size(), 10u);
    EXPECT_FALSE(r.lost);
    EXPECT_GT(r.best_weight, 0.f);
    EXPECT_LT(dist(track.head_px, s.person(1)->head_px), 25.f);  // 10 particles: noisier, measured < 18
  }
  EXPECT_EQ(t.step(track, s.inputs(), {}, 0).evaluated, 1);  // clamped up
  EXPECT_EQ(t.step(track, s.inputs(), {}, 1000).evaluated, 50);
}

TEST(Flpf, StepDoesNotAllocate) {
  Sequence s(kWalk);
  ASSERT_TRUE(s.error.empty()) << s.error;
  FlpfTracker t;
  ASSERT_TRUE(init_tracker(t, s.calib));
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
    occ.clear();
    (void)t.step(track, s.inputs(&occ), i % 2 ? std::span<const cv::Rect>(faces) : std::span<const cv::Rect>());
    allocs += scope.count();
  }
  EXPECT_EQ(allocs, 0u);
}

TEST(Flpf, BadInputsGiveADefinedResult) {
  Sequence s(kWalk);
  ASSERT_TRUE(s.error.empty()) << s.error;
  FlpfTracker t;
  Track track;
  ASSERT_TRUE(s.render(60));
  // Not initialised: nothing starts, nothing steps.
  t.start(track, s.person(1)->face_rect, 3.f, s.inputs());
  EXPECT_FALSE(track.active);
  EXPECT_FALSE(t.step(track, s.inputs(), {}).valid);
  ASSERT_TRUE(init_tracker(t, s.calib));
  // Bad start arguments leave the track inactive.
  t.start(track, s.person(1)->face_rect, NAN, s.inputs());
  EXPECT_FALSE(track.active);
  t.start(track, cv::Rect(), 3.f, s.inputs());
  EXPECT_FALSE(track.active);
  EXPECT_FALSE(t.step(track, s.inputs(), {}).valid);  // inactive
  ASSERT_TRUE(start_on(t, track, s, 1, 1));
  const Track before = track;
  const cv::Mat empty, small(120, 160, CV_8UC1, cv::Scalar(0)), wrong_type(240, 320, CV_16UC1, cv::Scalar(0));
  const cv::Mat depth_small(120, 160, CV_32FC1, cv::Scalar(2.0));
  OcclusionMap small_map;
  ASSERT_TRUE(small_map.init({160, 120}, SilhouetteConfig{}, hal::StereoCalibration::ideal({160, 120}, 200.0, 0.12)));
  FrameInputs cases[] = {
      {},
      {&empty, &empty, &empty, nullptr},
      {&small, s.inputs().depth, s.inputs().foreground, nullptr},
      {s.inputs().bins, &depth_small, s.inputs().foreground, nullptr},
      {s.inputs().bins, s.inputs().depth, &wrong_type, nullptr},
      {s.inputs().bins, &small, s.inputs().foreground, nullptr},
      {s.inputs().bins, s.inputs().depth, s.inputs().foreground, &small_map},
  };
  for (const FrameInputs& in : cases) {
    const StepResult r = t.step(track, in, {});
    EXPECT_FALSE(r.valid);
    EXPECT_EQ(r.evaluated, 0);
    EXPECT_EQ(track.head_px, before.head_px);
    EXPECT_EQ(track.age_frames, before.age_frames);
    EXPECT_EQ(t.observe(track, in, track.head_px, {}).weight, 0.f);
  }
  // A frame with nothing in it: every weight 0, position kept, a lost frame.
  const cv::Mat no_fg(240, 320, CV_8UC1, cv::Scalar(0));
  const cv::Mat no_depth(240, 320, CV_32FC1, cv::Scalar(std::numeric_limits<double>::quiet_NaN()));
  const FrameInputs blank{s.inputs().bins, &no_depth, &no_fg, nullptr};
  const StepResult r = t.step(track, blank, {});
  EXPECT_TRUE(r.valid);
  EXPECT_TRUE(r.lost);
  EXPECT_EQ(track.lost_frames, before.lost_frames) << "frames without support are the life cycle's count";
  EXPECT_EQ(track.head_px, before.head_px);
  // Faces far outside the image and a degenerate one do not matter.
  const cv::Rect odd[] = {cv::Rect(-500, -500, 10, 10), cv::Rect(5000, 10, 0, 0), cv::Rect(150, 100, 1, 1)};
  EXPECT_TRUE(t.step(track, s.inputs(), odd).valid);
}

// The five rule bases load as one; a missing one is named.
TEST(FlpfRuleBases, LoadTheFiveAndNameAMissingOne) {
  auto ok = load_flpf_rule_bases(RAPPORT_SOURCE_DIR "/config/fuzzy");
  ASSERT_TRUE(ok) << ok.message();
  EXPECT_EQ(ok.value().fsppdi.name(), "FSPPDI");
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "rapport_flpf_rules";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (const char* f : {"FSRI", "FSFI", "FSC", "FSPPDI"})
    std::filesystem::copy_file(std::string(RAPPORT_SOURCE_DIR "/config/fuzzy/") + f + ".fcl",
                               dir / (std::string(f) + ".fcl"));
  auto missing = load_flpf_rule_bases(dir.string());
  EXPECT_FALSE(missing);
  EXPECT_NE(missing.message().find("FSTI.fcl"), std::string::npos) << missing.message();
  std::filesystem::remove_all(dir);
}
