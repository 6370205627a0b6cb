// The Cues stage: cues added through a table alone run in the pipeline,
// person by person, nearest first, within the stage's budget; a cue that
// cannot finish in it is skipped and counted, and never holds up the frame.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "rapport/daemon/config.hpp"
#include "rapport/daemon/pipeline.hpp"
#include "rapport/drivers/camera/synthetic/driver.hpp"
#include "rapport/hal/clock.hpp"
#include "rapport/perception/cues/cue.hpp"
#include "rapport/perception/cues/cue_table.hpp"
#include "rapport/perception/scores/score_systems.hpp"

namespace {

using namespace rapport;
namespace cues = rapport::perception::cues;
namespace scores = rapport::perception::scores;

// What the test cues saw, across the pipeline thread and the test.
struct Seen {
  std::atomic<int> inits{0}, starts{0}, processed{0}, reports{0}, out_of_order{0};
};
Seen g_seen;

// Marks each person it processed (interest = 0.25 + its process count's
// parity bit), and checks that a frame's people come nearest first.
class CountingCue final : public cues::Cue {
 public:
  Status init(const cues::CueSetup& setup) override {
    ++g_seen.inits;
    return setup.calib.image_size.width > 0 ? Status::ok() : Status::error("no calibration");
  }
  void start(int slot) noexcept override {
    ++g_seen.starts;
    runs_[static_cast<std::size_t>(slot)] = 0;
  }
  void process(const cues::CueFrame& frame, const cues::CuePerson& person) noexcept override {
    ++g_seen.processed;
    if (frame.sequence == last_sequence_ && person.out->distance_m < last_distance_) ++g_seen.out_of_order;
    last_sequence_ = frame.sequence;
    last_distance_ = person.out->distance_m;
    ++runs_[static_cast<std::size_t>(person.slot)];
  }
  void report(int slot, hal::Person& out) const noexcept override {
    ++g_seen.reports;
    out.interest = runs_[static_cast<std::size_t>(slot)] > 0 ? 0.25f : 0.f;
  }

 private:
  std::array<int, hal::kMaxPeople> runs_{};
  std::uint64_t last_sequence_ = ~0ull;
  float last_distance_ = 0.f;
};

// Spins for longer than the whole Cues budget.
class SlowCue final : public cues::Cue {
 public:
  Status init(const cues::CueSetup&) override { return Status::ok(); }
  void start(int) noexcept override {}
  void process(const cues::CueFrame&, const cues::CuePerson&) noexcept override {
    ++g_seen.processed;
    const std::int64_t until = hal::mono_ns() + 30'000'000;
    while (hal::mono_ns() < until) {
    }
  }
  void report(int, hal::Person& out) const noexcept override { out.human_response = 0.5f; }
};

// Cheap, but one run in the middle takes longer than the whole stage.
class SpikyCue final : public cues::Cue {
 public:
  Status init(const cues::CueSetup&) override { return Status::ok(); }
  void start(int) noexcept override {}
  void process(const cues::CueFrame&, const cues::CuePerson&) noexcept override {
    if (++g_seen.processed == 60) {
      const std::int64_t until = hal::mono_ns() + 20'000'000;
      while (hal::mono_ns() < until) {
      }
    }
  }
  void report(int, hal::Person&) const noexcept override {}
};

constexpr cues::CueEntry kSpiky[] = {{"spiky", &cues::make_cue<SpikyCue>}};
constexpr cues::CueEntry kCounting[] = {{"counting", &cues::make_cue<CountingCue>}};
constexpr cues::CueEntry kSlow[] = {{"slow", &cues::make_cue<SlowCue>}};

daemon::Config two_people_config(int frames) {
  daemon::Config c;
  auto& synthetic = c.source.options_of<drivers::synthetic::SyntheticDriver::Options>("synthetic");
  synthetic.scenario = RAPPORT_SOURCE_DIR "/tests/scenarios/daemon_people.toml";
  synthetic.source.pacing = drivers::synthetic::Pacing::AsFastAsPossible;  // every frame, in order
  c.detection.fuzzy_dir = RAPPORT_SOURCE_DIR "/config/fuzzy";
  c.realtime.lock_memory = false;
  c.max_frames = frames;
  // A long frame (the source is unpaced, so this is budget only): under a
  // sanitizer on a loaded machine detection and tracking can use all of a
  // 15 fps frame, and then no cue gets its turn. These tests are about the
  // Cues stage's own budget, which stays as configured.
  c.pipeline.budget.fps = 5.0;
  return c;
}

daemon::StatusSnapshot run(const daemon::Config& c, std::span<const cues::CueEntry> table) {
  auto source = daemon::make_source(c);
  EXPECT_TRUE(source) << source.message();
  daemon::Pipeline p(c, std::move(source.value()), table);
  const Status s = p.start();
  EXPECT_TRUE(s) << s.message();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  while (!p.finished() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(p.finished()) << "the run did not reach its frame count";
  p.request_stop();
  p.join();
  daemon::StatusSnapshot snap;
  p.read_snapshot(snap);
  return snap;
}

TEST(CuesStage, ACueInTheTableRunsPerPersonNearestFirst) {
  g_seen.inits = g_seen.starts = g_seen.processed = g_seen.reports = g_seen.out_of_order = 0;
  const daemon::StatusSnapshot s = run(two_people_config(220), kCounting);
  EXPECT_EQ(g_seen.inits.load(), 1);
  // Both people are followed by the end; each track started the cue's slot.
  ASSERT_EQ(s.people.count, 2);
  EXPECT_GE(g_seen.starts.load(), 2);
  EXPECT_GT(g_seen.processed.load(), 100);
  EXPECT_EQ(g_seen.processed.load(), static_cast<int>(s.totals.cue_runs));
  EXPECT_EQ(g_seen.reports.load(), g_seen.processed.load());  // nothing skipped within budget
  EXPECT_EQ(s.totals.cue_skips, 0u);
  EXPECT_EQ(g_seen.out_of_order.load(), 0);
  // Its report reached the published people.
  for (const hal::Person& p : s.people.view()) EXPECT_FLOAT_EQ(p.interest, 0.25f) << p.id;
  const auto cues = static_cast<std::size_t>(realtime::Stage::Cues);
  EXPECT_LT(s.stages[cues].p99_ms, 8.f);
  EXPECT_EQ(s.stages[cues].overruns, 0u);
  EXPECT_EQ(s.allocations_per_frame, 0.0);
}

TEST(CuesStage, OneSlowRunDoesNotSkipACheapCue) {
  g_seen.processed = 0;
  const daemon::StatusSnapshot s = run(two_people_config(220), kSpiky);
  ASSERT_EQ(s.people.count, 2);
  EXPECT_GT(g_seen.processed.load(), 100);
  EXPECT_LE(s.totals.cue_skips, 2u);
}

// The cues rapport ships (the real table: the face cue, the scores) fill the
// published people, within budget and without allocating per frame, by
// either face method.
class ShippedCues : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedCues, FillThePeople) {
  daemon::Config c = two_people_config(220);
  c.cues.face_method = GetParam();
  // What the cues publish is under test here, not the budget (the tests
  // above are): a roomy Cues stage, so that a loaded test machine, where a
  // face takes several times its benchmark cost, does not skip them.
  c.pipeline.budget.stage_budget_ms[static_cast<std::size_t>(realtime::Stage::Cues)] = 40.0;
  const daemon::StatusSnapshot s = run(c, cues::cue_table());
  ASSERT_EQ(s.people.count, 2);
  EXPECT_LE(s.totals.cue_skips * 50, s.totals.cue_runs);
  EXPECT_GT(s.totals.cue_runs, 6u * 150u);  // six cues, two people over most of 220 frames
  scores::ScoreSystems systems;
  ASSERT_TRUE(systems.init(""));
  for (const hal::Person& p : s.people.view()) {
    ASSERT_GE(p.head_pose, 0) << p.id;
    ASSERT_LE(p.head_pose, 2) << p.id;
    EXPECT_NEAR(p.head_pose_prob[0] + p.head_pose_prob[1] + p.head_pose_prob[2], 1.f, 1e-4f);
    EXPECT_GE(p.head_pose_prob[p.head_pose],
              std::max(p.head_pose_prob[0], std::max(p.head_pose_prob[1], p.head_pose_prob[2])) - 1e-6f);
    EXPECT_GE(p.smile, 0.f);
    EXPECT_LE(p.smile, 1.f);
    EXPECT_GE(p.average_frontal_face, 0.f);
    EXPECT_LE(p.average_frontal_face, 1.f);
    EXPECT_LE(p.average_smile, p.average_frontal_face + 1e-6f);  // a smile is only counted on a found face
    EXPECT_LT(std::fabs(p.yaw_deg), 90.f);
    // Head motion: compared two faces by now; its label is the largest of
    // a partition of unity, so at least 0.5.
    ASSERT_GE(p.head_motion, 0) << p.id;
    ASSERT_LE(p.head_motion, 2) << p.id;
    EXPECT_GE(p.head_motion_degree, 0.5f);
    EXPECT_LE(p.head_motion_degree, 1.f);
    EXPECT_GE(p.head_motion_hm, 0.f);
    EXPECT_LE(p.head_motion_hm, 1.f);
    EXPECT_FALSE(p.gestures_gated);  // [cues] gate_on_interest is off by default
    // The scores are their systems' outputs for the cues published with them.
    EXPECT_GE(p.attention, 0.f);
    EXPECT_LE(p.attention, 1.f);
    EXPECT_NEAR(p.interest,
                systems.interest(static_cast<double>(p.attention), static_cast<double>(p.distance_m),
                                 static_cast<double>(p.angle_deg)),
                1e-5);
    const scores::ResponseInputs in{static_cast<double>(p.average_frontal_face), static_cast<double>(p.average_smile),
                                    static_cast<double>(p.arms_information),
                                    1.0 - static_cast<double>(p.occluded_fraction), static_cast<double>(p.distance_m)};
    EXPECT_NEAR(p.human_response, systems.human_response(in).hr, 1e-5);
    EXPECT_GT(p.human_response, 0.f) << "two people in view, faces found: " << p.average_frontal_face;
  }
  EXPECT_EQ(s.allocations_per_frame, 0.0);
}

INSTANTIATE_TEST_SUITE_P(FaceMethods, ShippedCues, ::testing::Values("cnn", "pca_svm"),
                         [](const ::testing::TestParamInfo<const char*>& p) { return std::string(p.param); });

TEST(CuesStage, ACueThatCannotFinishIsSkippedAndCountedNotWaitedFor) {
  g_seen.processed = 0;
  const daemon::StatusSnapshot s = run(two_people_config(220), kSlow);
  ASSERT_EQ(s.people.count, 2);
  // It ran until its cost was known, then only when it could fit: never,
  // since it costs more than the whole stage, but for a rare retry (its
  // estimate eases while it is skipped, for cues that were slow for a while).
  EXPECT_GE(g_seen.processed.load(), 1);
  EXPECT_LE(g_seen.processed.load(), 12);
  EXPECT_EQ(static_cast<int>(s.totals.cue_runs), g_seen.processed.load());
  EXPECT_GT(s.totals.cue_skips, 10u * s.totals.cue_runs);
  // Skipped, it still reports what it has.
  for (const hal::Person& p : s.people.view()) EXPECT_FLOAT_EQ(p.human_response, 0.5f);
  const auto cues = static_cast<std::size_t>(realtime::Stage::Cues);
  EXPECT_LE(s.stages[cues].overruns, s.totals.cue_runs);
  EXPECT_EQ(s.processed, 220u);
}

}  // namespace
