// The tracking scores (tools/rapport-eval/track_metrics) on hand-made
// sequences, one per association rule.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "track_metrics.hpp"

namespace {

using rapport::eval::SeedSummary;
using rapport::eval::TrackedHead;
using rapport::eval::TrackMetrics;
using rapport::eval::TrackScorer;
using rapport::eval::TruthHead;

struct Frame {
  std::vector<TruthHead> truth;
  std::vector<TrackedHead> tracks;
};

TruthHead person(int id, float x, float y, float w = 20.f, bool visible = true) {
  return TruthHead{id, {x, y}, w, visible};
}
TrackedHead track(int id, float x, float y, float w = 20.f) { return TrackedHead{id, {x, y}, w}; }

TrackMetrics score(const std::vector<Frame>& frames) {
  TrackScorer s;
  for (const Frame& f : frames) s.add_frame(f.truth, f.tracks);
  return s.result();
}

// Two people walking apart and back, each followed exactly by its own track.
std::vector<Frame> two_walkers(int n, int id_a = 1, int id_b = 2) {
  std::vector<Frame> out;
  for (int i = 0; i < n; ++i) {
    const float dx = static_cast<float>(i);
    out.push_back({{person(id_a, 100.f - dx, 80.f), person(id_b, 200.f + dx, 90.f, 30.f)},
                   {track(id_a * 10, 100.f - dx, 80.f), track(id_b * 10, 200.f + dx, 90.f, 30.f)}});
  }
  return out;
}

TEST(TrackMetrics, PerfectTrackingScoresZero) {
  const TrackMetrics m = score(two_walkers(20));
  EXPECT_EQ(m.frames, 20);
  EXPECT_EQ(m.truth_visible, 40);
  EXPECT_EQ(m.matched, 40);
  EXPECT_EQ(m.lost_frames, 0);
  EXPECT_EQ(m.id_switches, 0);
  EXPECT_EQ(m.reacquired, 0);
  EXPECT_EQ(m.false_tracks, 0);
  EXPECT_EQ(m.tracks, 2);
  EXPECT_EQ(m.error_frames, 40);
  EXPECT_DOUBLE_EQ(m.rmse_px, 0.0);
  EXPECT_DOUBLE_EQ(m.size_rmse_px, 0.0);
}

TEST(TrackMetrics, RmseIsRootOfMeanSquares) {
  // Errors 5 px (3-4-5) and 0 px alternately: RMSE sqrt(25 / 2); sizes off by
  // 2 then 4 px: sqrt((4 + 16) / 2).
  std::vector<Frame> f;
  for (int i = 0; i < 10; ++i) {
    const bool odd = i % 2;
    f.push_back({{person(1, 50.f, 50.f)}, {track(7, odd ? 53.f : 50.f, odd ? 54.f : 50.f, odd ? 22.f : 16.f)}});
  }
  const TrackMetrics m = score(f);
  EXPECT_EQ(m.matched, 10);
  EXPECT_NEAR(m.rmse_px, std::sqrt(12.5), 1e-9);
  EXPECT_NEAR(m.size_rmse_px, std::sqrt(10.0), 1e-9);
  EXPECT_NEAR(m.max_error_px, 5.0, 1e-6);
  EXPECT_EQ(m.drift_frames, 0);
}

TEST(TrackMetrics, GateIsOneFaceWidthWithAFloor) {
  // 20 px face: 20 px away matches, 20.5 does not.
  EXPECT_EQ(score({{{person(1, 0.f, 0.f, 20.f)}, {track(1, 20.f, 0.f)}}}).matched, 1);
  EXPECT_EQ(score({{{person(1, 0.f, 0.f, 20.f)}, {track(1, 20.5f, 0.f)}}}).matched, 0);
  // A 4 px face still gets the 8 px floor.
  EXPECT_EQ(score({{{person(1, 0.f, 0.f, 4.f)}, {track(1, 0.f, 7.5f)}}}).matched, 1);
  EXPECT_EQ(score({{{person(1, 0.f, 0.f, 4.f)}, {track(1, 0.f, 8.5f)}}}).matched, 0);
}

TEST(TrackMetrics, GreedyNearestPairFirst) {
  // Track 1 is nearest B; track 2 reaches only B. Greedy gives B to track 1,
  // leaving A lost and track 2 false (a maximum matching would pair 1-A,
  // 2-B): the documented rule, not an optimal assignment.
  const TrackMetrics m = score({{{person(1, 0.f, 0.f, 8.f), person(2, 8.f, 0.f, 8.f)},
                                 {track(1, 7.f, 0.f, 8.f), track(2, 11.f, 0.f, 8.f)}}});
  EXPECT_EQ(m.matched, 1);
  EXPECT_EQ(m.lost_frames, 1);
  EXPECT_EQ(m.false_tracks, 1);
}

TEST(TrackMetrics, InvisiblePeopleAreNotMatchedOrLost) {
  const TrackMetrics m = score({{{person(1, 0.f, 0.f, 20.f, false)}, {track(1, 0.f, 0.f)}}});
  EXPECT_EQ(m.truth_visible, 0);
  EXPECT_EQ(m.lost_frames, 0);
  EXPECT_EQ(m.false_tracks, 1);
  EXPECT_EQ(m.error_frames, 0);
  EXPECT_TRUE(std::isnan(m.rmse_px));
}

TEST(TrackMetrics, OneTrackHoppingOntoAnotherIsOneSwitch) {
  // Tracks 10 (A) and 20 (B); at frame 10 track 20 wanders off and track 10
  // jumps onto B. B is now matched to 10 while its old track 20 lives: one
  // switch; A is lost; 20 is a false track.
  auto f = two_walkers(10);
  for (int i = 0; i < 5; ++i)
    f.push_back({{person(1, 100.f, 80.f), person(2, 200.f, 90.f, 30.f)},
                 {track(10, 200.f, 90.f, 30.f), track(20, 300.f, 200.f, 30.f)}});
  const TrackMetrics m = score(f);
  EXPECT_EQ(m.id_switches, 1);
  EXPECT_EQ(m.reacquired, 0);
  EXPECT_EQ(m.lost_frames, 5);
  EXPECT_EQ(m.false_tracks, 5);
}

TEST(TrackMetrics, ExchangingTwoTracksIsTwoSwitchesAndCostsRmse) {
  // At frame 10 the tracker swaps the two identities (one switch per person,
  // CLEAR-MOT style). Every track is matched, so nothing is lost, but each
  // is now 100 px from the person it was bound to.
  auto f = two_walkers(10);
  for (int i = 0; i < 10; ++i)
    f.push_back({{person(1, 100.f, 100.f), person(2, 200.f, 100.f)},
                 {track(10, 200.f, 100.f), track(20, 100.f, 100.f)}});
  const TrackMetrics m = score(f);
  EXPECT_EQ(m.id_switches, 2);
  EXPECT_EQ(m.lost_frames, 0);
  EXPECT_EQ(m.matched, 40);
  EXPECT_EQ(m.error_frames, 40);
  // 20 exact samples before the swap, then 20 at 100 px.
  EXPECT_NEAR(m.rmse_px, std::sqrt(20 * 100.0 * 100.0 / 40), 1e-9);
  EXPECT_EQ(m.drift_frames, 20);
}

TEST(TrackMetrics, DriftBeyondTheGateIsLostAndInTheRmse) {
  // The track slides right by 5 px a frame from the person (20 px face):
  // frames 0-4 within the gate (0..20 px), frames 5-9 beyond it. A gated
  // RMSE would see only the first five; ours sees all ten.
  std::vector<Frame> f;
  double ss = 0.0;
  for (int i = 0; i < 10; ++i) {
    const float e = 5.f * static_cast<float>(i);
    f.push_back({{person(1, 100.f, 100.f)}, {track(3, 100.f + e, 100.f)}});
    ss += static_cast<double>(e) * static_cast<double>(e);
  }
  const TrackMetrics m = score(f);
  EXPECT_EQ(m.matched, 5);
  EXPECT_EQ(m.lost_frames, 5);
  EXPECT_EQ(m.false_tracks, 5);
  EXPECT_EQ(m.drift_frames, 5);
  EXPECT_EQ(m.error_frames, 10);
  EXPECT_NEAR(m.rmse_px, std::sqrt(ss / 10), 1e-9);
  EXPECT_NEAR(m.max_error_px, 45.0, 1e-6);
  EXPECT_GT(m.rmse_px, 25.0);
}

TEST(TrackMetrics, DriftOntoSomeoneElseIsMeasuredAgainstTheBoundPerson) {
  // Track 5 starts on A and moves onto B (who has no track). B is then
  // matched to it -- B's first match, so no switch -- and A is lost, but the
  // error stays against A: 80 px.
  std::vector<Frame> f;
  for (int i = 0; i < 5; ++i)
    f.push_back({{person(1, 100.f, 100.f), person(2, 180.f, 100.f)}, {track(5, 100.f, 100.f)}});
  for (int i = 0; i < 5; ++i)
    f.push_back({{person(1, 100.f, 100.f), person(2, 180.f, 100.f)}, {track(5, 180.f, 100.f)}});
  const TrackMetrics m = score(f);
  EXPECT_EQ(m.id_switches, 0);
  EXPECT_EQ(m.matched, 10);
  EXPECT_EQ(m.lost_frames, 10);  // B for 5 frames, then A for 5
  EXPECT_EQ(m.error_frames, 10);
  EXPECT_NEAR(m.rmse_px, std::sqrt(5 * 80.0 * 80.0 / 10), 1e-9);
}

TEST(TrackMetrics, NewTrackAfterTheOldDiedIsReacquiredNotASwitch) {
  // A is tracked by 1, leaves view (track 1 ends), returns and is picked up
  // by a new track 2.
  std::vector<Frame> f;
  for (int i = 0; i < 5; ++i) f.push_back({{person(1, 50.f, 50.f)}, {track(1, 50.f, 50.f)}});
  for (int i = 0; i < 5; ++i) f.push_back({{person(1, -30.f, 50.f, 20.f, false)}, {}});
  for (int i = 0; i < 5; ++i) f.push_back({{person(1, 50.f, 50.f)}, {track(2, 50.f, 50.f)}});
  const TrackMetrics m = score(f);
  EXPECT_EQ(m.id_switches, 0);
  EXPECT_EQ(m.reacquired, 1);
  EXPECT_EQ(m.tracks, 2);
  EXPECT_EQ(m.lost_frames, 0);
  EXPECT_DOUBLE_EQ(m.rmse_px, 0.0);
}

TEST(TrackMetrics, NewTrackWhileTheOldLivesIsASwitch) {
  // As above, but track 1 survives (stuck at the border) when A comes back
  // under track 2: the tracker has two identities for A.
  std::vector<Frame> f;
  for (int i = 0; i < 5; ++i) f.push_back({{person(1, 50.f, 50.f)}, {track(1, 50.f, 50.f)}});
  for (int i = 0; i < 5; ++i) f.push_back({{person(1, -30.f, 50.f, 20.f, false)}, {track(1, 2.f, 50.f)}});
  for (int i = 0; i < 5; ++i) f.push_back({{person(1, 50.f, 50.f)}, {track(1, 2.f, 50.f), track(2, 50.f, 50.f)}});
  const TrackMetrics m = score(f);
  EXPECT_EQ(m.id_switches, 1);
  EXPECT_EQ(m.reacquired, 0);
  EXPECT_EQ(m.coasting_frames, 5);
  EXPECT_EQ(m.false_tracks, 10);  // 5 coasting, then 5 stuck beside A
  // Track 1 is 48 px from A in the last 5 frames; track 2 is exact.
  EXPECT_EQ(m.error_frames, 15);
  EXPECT_NEAR(m.rmse_px, std::sqrt(5 * 48.0 * 48.0 / 15), 1e-9);
}

TEST(TrackMetrics, CoastingThroughAnOcclusionHasNoErrorSamples) {
  std::vector<Frame> f;
  for (int i = 0; i < 4; ++i) f.push_back({{person(1, 50.f, 50.f)}, {track(1, 51.f, 50.f)}});
  for (int i = 0; i < 3; ++i) f.push_back({{person(1, 50.f, 50.f, 20.f, false)}, {track(1, 90.f, 50.f)}});
  for (int i = 0; i < 4; ++i) f.push_back({{person(1, 50.f, 50.f)}, {track(1, 51.f, 50.f)}});
  const TrackMetrics m = score(f);
  EXPECT_EQ(m.coasting_frames, 3);
  EXPECT_EQ(m.false_tracks, 3);
  EXPECT_EQ(m.error_frames, 8);
  EXPECT_NEAR(m.rmse_px, 1.0, 1e-9);
  EXPECT_EQ(m.id_switches + m.reacquired, 0);
}

TEST(TrackMetrics, UnboundTracksAreFalseWithoutError) {
  // A track on a poster far from anyone never binds, so it adds no error.
  std::vector<Frame> f;
  for (int i = 0; i < 6; ++i) f.push_back({{person(1, 50.f, 50.f)}, {track(1, 50.f, 50.f), track(2, 250.f, 40.f)}});
  const TrackMetrics m = score(f);
  EXPECT_EQ(m.false_tracks, 6);
  EXPECT_EQ(m.coasting_frames, 0);
  EXPECT_EQ(m.error_frames, 6);
  EXPECT_DOUBLE_EQ(m.rmse_px, 0.0);
}

TEST(TrackMetrics, AReusedIdAfterATrackEndedIsANewTrack) {
  // Id 4 follows A, vanishes for a frame, then reappears on B: a new track
  // bound to B, so no error against A, and B's first match is no switch.
  std::vector<Frame> f;
  for (int i = 0; i < 3; ++i) f.push_back({{person(1, 50.f, 50.f), person(2, 150.f, 50.f)}, {track(4, 50.f, 50.f)}});
  f.push_back({{person(1, 50.f, 50.f), person(2, 150.f, 50.f)}, {}});
  for (int i = 0; i < 3; ++i) f.push_back({{person(1, 50.f, 50.f), person(2, 150.f, 50.f)}, {track(4, 150.f, 50.f)}});
  const TrackMetrics m = score(f);
  EXPECT_EQ(m.tracks, 2);
  EXPECT_EQ(m.id_switches, 0);
  EXPECT_DOUBLE_EQ(m.rmse_px, 0.0);
}

TEST(TrackMetrics, RepeatedIdsInAFrameAreRejected) {
  TrackScorer s;
  const std::vector<TruthHead> two_same = {person(1, 0.f, 0.f), person(1, 50.f, 0.f)};
  const std::vector<TrackedHead> none;
  EXPECT_THROW(s.add_frame(two_same, none), std::invalid_argument);
  const std::vector<TruthHead> one = {person(1, 0.f, 0.f)};
  const std::vector<TrackedHead> dup = {track(3, 0.f, 0.f), track(3, 9.f, 0.f)};
  EXPECT_THROW(s.add_frame(one, dup), std::invalid_argument);
  const std::vector<TrackedHead> nan = {track(3, std::nanf(""), 0.f)};
  EXPECT_THROW(s.add_frame(one, nan), std::invalid_argument);
  // A hidden person's position is not used, so it may be anything.
  const std::vector<TruthHead> hidden = {person(1, std::nanf(""), 0.f, 20.f, false)};
  EXPECT_NO_THROW(s.add_frame(hidden, none));
}

// A sequence with a bit of everything: noise, an exchange, a drift, a
// re-entry, a poster track.
std::vector<Frame> messy(int p0, int t0) {
  std::vector<Frame> f;
  for (int i = 0; i < 30; ++i) {
    const float fi = static_cast<float>(i);
    const bool swapped = i >= 12 && i < 18;
    const bool a_away = i >= 20 && i < 24;
    Frame fr;
    fr.truth = {person(p0 + 1, 60.f + fi, 80.f, 24.f, !a_away), person(p0 + 2, 160.f - fi, 85.f, 18.f)};
    const float ax = 60.f + fi + std::sin(fi) * 3.f, bx = 160.f - fi + std::cos(fi) * 4.f;
    if (!a_away) fr.tracks.push_back(track(t0 + (i >= 24 ? 3 : 1), swapped ? bx : ax, 81.f, 25.f));
    fr.tracks.push_back(track(t0 + 2, swapped ? ax : bx + (i > 25 ? 30.f : 0.f), 84.f, 17.f));
    if (i % 7 == 0) fr.tracks.push_back(track(t0 + 9, 300.f, 20.f));
    f.push_back(std::move(fr));
  }
  return f;
}

void expect_same(const TrackMetrics& a, const TrackMetrics& b) {
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.truth_visible, b.truth_visible);
  EXPECT_EQ(a.matched, b.matched);
  EXPECT_EQ(a.lost_frames, b.lost_frames);
  EXPECT_EQ(a.id_switches, b.id_switches);
  EXPECT_EQ(a.reacquired, b.reacquired);
  EXPECT_EQ(a.track_frames, b.track_frames);
  EXPECT_EQ(a.false_tracks, b.false_tracks);
  EXPECT_EQ(a.coasting_frames, b.coasting_frames);
  EXPECT_EQ(a.tracks, b.tracks);
  EXPECT_EQ(a.error_frames, b.error_frames);
  EXPECT_EQ(a.drift_frames, b.drift_frames);
  EXPECT_NEAR(a.rmse_px, b.rmse_px, 1e-9);
  EXPECT_NEAR(a.size_rmse_px, b.size_rmse_px, 1e-9);
  EXPECT_DOUBLE_EQ(a.max_error_px, b.max_error_px);
}

TEST(TrackMetrics, MergingEqualsScoringTheConcatenation) {
  const auto s1 = messy(0, 100), s2 = messy(10, 200);
  TrackMetrics merged = score(s1);
  const TrackMetrics m2 = score(s2);
  // The sequence exercises the rules it is meant to, so the check is not vacuous.
  EXPECT_GT(m2.id_switches, 0);
  EXPECT_GT(m2.reacquired, 0);
  EXPECT_GT(m2.lost_frames, 0);
  EXPECT_GT(m2.false_tracks, 0);
  merged.add(m2);
  auto both = s1;
  both.insert(both.end(), s2.begin(), s2.end());
  expect_same(merged, score(both));
  // RMSE merges by squares, not by averaging the two RMSEs.
  const TrackMetrics m1 = score(s1);
  EXPECT_NEAR(merged.rmse_px * merged.rmse_px * static_cast<double>(merged.error_frames),
              m1.rmse_px * m1.rmse_px * static_cast<double>(m1.error_frames) +
                  m2.rmse_px * m2.rmse_px * static_cast<double>(m2.error_frames),
              1e-6);
}

TEST(TrackMetrics, JsonHasTheHeadlineKeysAndNullForUndefined) {
  const auto j = rapport::eval::to_json(score(two_walkers(3)));
  for (const char* k : {"rmse_px", "size_rmse_px", "id_switches", "lost_frames", "false_tracks", "reacquired"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["rmse_px"].get<double>(), 0.0);
  const auto empty = rapport::eval::to_json(TrackMetrics{});
  EXPECT_TRUE(empty["rmse_px"].is_null());
  EXPECT_TRUE(empty["recall"].is_null());
}

TEST(TrackMetrics, SeedSpreadIsMeanSdMinMax) {
  // Three seeds with a constant offset of 2, 4 and 6 px: RMSEs 2, 4, 6
  // (mean 4, sample sd 2); a fourth with no error samples is left out.
  std::vector<TrackMetrics> seeds;
  for (float off : {2.f, 4.f, 6.f}) {
    std::vector<Frame> f;
    for (int i = 0; i < 5; ++i) f.push_back({{person(1, 50.f, 50.f)}, {track(1, 50.f + off, 50.f)}});
    seeds.push_back(score(f));
  }
  seeds.push_back(score({{{person(1, 50.f, 50.f)}, {}}}));
  const SeedSummary s = rapport::eval::summarize_seeds(seeds);
  EXPECT_EQ(s.seeds, 4);
  ASSERT_EQ(s.metrics.front().first, "rmse_px");
  const auto& r = s.metrics.front().second;
  EXPECT_EQ(r.n, 3);
  EXPECT_NEAR(r.mean, 4.0, 1e-9);
  EXPECT_NEAR(r.sd, 2.0, 1e-9);
  EXPECT_NEAR(r.min, 2.0, 1e-9);
  EXPECT_NEAR(r.max, 6.0, 1e-9);
  // Lost frames are defined for every seed: 0, 0, 0, 1.
  const auto j = rapport::eval::seeds_json(seeds);
  EXPECT_EQ(j["seeds"].get<int>(), 4);
  EXPECT_EQ(j["lost_frames"]["n"].get<int>(), 4);
  EXPECT_NEAR(j["lost_frames"]["mean"].get<double>(), 0.25, 1e-9);
  EXPECT_NEAR(j["lost_frames"]["max"].get<double>(), 1.0, 1e-9);
  // Pooled: RMSE over all 15 samples, not the mean of the three RMSEs.
  EXPECT_NEAR(j["pooled"]["rmse_px"].get<double>(), std::sqrt((4.0 + 16.0 + 36.0) / 3), 1e-4);
  EXPECT_EQ(j["pooled"]["frames"].get<int>(), 16);
}

}  // namespace
