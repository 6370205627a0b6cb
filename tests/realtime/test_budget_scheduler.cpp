#include "rapport/realtime/budget_scheduler.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>

namespace rt = rapport::realtime;
using rt::Stage;

namespace {
// A fake monotonic clock the tests move by hand.
std::int64_t g_fake_ns = 0;
std::int64_t fake_clock() noexcept { return g_fake_ns; }
void advance_ms(double ms) { g_fake_ns += static_cast<std::int64_t>(ms * 1e6); }

// The budgets the arithmetic below is written against (not the defaults,
// which the configuration owns): acquire 2, detect 20, trackers 6 each,
// cues 10, publish 2 ms at 15 fps.
rt::BudgetConfig test_budgets() {
  rt::BudgetConfig c;
  c.fps = 15.0;
  c.stage_budget_ms = {2.0, 20.0, 6.0, 6.0, 6.0, 6.0, 10.0, 2.0};
  return c;
}

class BudgetSchedulerTest : public ::testing::Test {
 protected:
  void SetUp() override { g_fake_ns = 1'000'000'000; }
};
}  // namespace

TEST(BudgetStages, NamedFromTheOneTable) {
  for (std::size_t i = 0; i < rt::kStageCount; ++i)
    EXPECT_STREQ(rt::stage_name(static_cast<Stage>(i)), rt::kStageNames[i]) << i;
  EXPECT_STREQ(rt::stage_name(Stage::Count), "?");
  EXPECT_STREQ(rt::stage_name(rt::tracker_stage(rt::kTrackerSlots - 1)), "track3");
  EXPECT_EQ(rt::tracker_stage(0), Stage::Track0);
  EXPECT_EQ(rt::tracker_stage(3), Stage::Track3);
}

TEST(BudgetConfig, DefaultsFitTheFrame) {
  rt::BudgetConfig c;
  EXPECT_TRUE(c.valid());
  double sum = 0;
  for (double b : c.stage_budget_ms) sum += b;
  EXPECT_LE(sum, 1000.0 / c.fps);
  c.stage_budget_ms[1] = 60.0;  // now 98 ms > 66.7 ms
  EXPECT_FALSE(c.valid());
  rt::BudgetConfig z;
  z.fps = 0;
  EXPECT_FALSE(z.valid());
}

TEST_F(BudgetSchedulerTest, InvalidConfigFallsBackToDefaults) {
  rt::BudgetConfig c;
  c.fps = -3;
  rt::BudgetScheduler s(c, &fake_clock);
  EXPECT_FALSE(s.config_was_valid());
  EXPECT_EQ(s.frame_budget_ns(), 66'666'667);
}

TEST_F(BudgetSchedulerTest, FrameBudgetAndDeadlineMisses) {
  rt::BudgetScheduler s(test_budgets(), &fake_clock);
  EXPECT_EQ(s.frame_budget_ns(), 66'666'667);
  EXPECT_EQ(s.stage_budget_ns(Stage::Detect), 20'000'000);
  const double frame_ms[] = {30, 66, 67, 100, 10, 66.7};
  for (double ms : frame_ms) {
    s.begin_frame();
    advance_ms(ms);
    s.end_frame();
  }
  EXPECT_EQ(s.frames(), 6u);
  EXPECT_EQ(s.deadline_misses(), 3u);  // 67, 100, 66.7 (> 66.6667)
  EXPECT_EQ(s.frame_histogram().max_ns(), 100'000'000);
  EXPECT_EQ(s.end_frame(), 0);  // no frame open: ignored
  EXPECT_EQ(s.frames(), 6u);
}

TEST_F(BudgetSchedulerTest, StageTimerRecordsDurationsAndOverruns) {
  rt::BudgetScheduler s(test_budgets(), &fake_clock);
  // Detect takes 1..100 ms over 100 frames; its budget is 20 ms.
  for (int i = 1; i <= 100; ++i) {
    s.begin_frame();
    {
      auto t = s.stage(Stage::Acquire);
      advance_ms(1);
    }
    {
      auto t = s.stage(Stage::Detect);
      advance_ms(i);
    }
    s.end_frame();
  }
  const auto d = s.stage_summary(Stage::Detect);
  EXPECT_EQ(d.count, 100u);
  EXPECT_EQ(d.overruns, 80u);  // 21..100 ms
  EXPECT_NEAR(static_cast<double>(d.p50_ns), 50e6, 50e6 * 0.035);
  EXPECT_NEAR(static_cast<double>(d.p99_ns), 99e6, 99e6 * 0.035);
  EXPECT_EQ(d.max_ns, 100'000'000);
  const auto a = s.stage_summary(Stage::Acquire);
  EXPECT_EQ(a.count, 100u);
  EXPECT_EQ(a.overruns, 0u);
  EXPECT_EQ(a.p99_ns, 1'000'000);
  // Frame = 1 + i ms; > 66.67 ms for i >= 66: 35 frames.
  EXPECT_EQ(s.deadline_misses(), 35u);
  EXPECT_EQ(s.frame_summary().overruns, 35u);
  EXPECT_EQ(s.stage_summary(Stage::Cues).count, 0u);
}

TEST_F(BudgetSchedulerTest, StageTimerStopIsIdempotentAndMoveSafe) {
  rt::BudgetScheduler s({}, &fake_clock);
  {
    auto t = s.stage(Stage::Publish);
    advance_ms(3);
    EXPECT_EQ(t.stop(), 3'000'000);
    advance_ms(50);
    EXPECT_EQ(t.stop(), 0);
    auto moved = std::move(t);
  }
  {
    auto t = s.stage(Stage::Cues);
    advance_ms(2);
    auto moved = std::move(t);  // only `moved` records
  }
  EXPECT_EQ(s.stage_histogram(Stage::Publish).count(), 1u);
  EXPECT_EQ(s.stage_overruns(Stage::Publish), 1u);  // 3 ms > 2 ms
  EXPECT_EQ(s.stage_histogram(Stage::Cues).count(), 1u);
  EXPECT_EQ(s.stage_histogram(Stage::Cues).max_ns(), 2'000'000);
}

TEST_F(BudgetSchedulerTest, TrackerAllowanceArithmetic) {
  rt::BudgetScheduler s(test_budgets(), &fake_clock);
  s.begin_frame();
  advance_ms(10);
  auto a = s.tracker_slot(0);  // 6 ms budget from now
  EXPECT_EQ(a.remaining_ns(), 6'000'000);
  EXPECT_FALSE(a.exhausted());
  EXPECT_EQ(a.units_affordable(40'000), 150);  // 40 us per particle
  advance_ms(4.5);
  EXPECT_EQ(a.remaining_ns(), 1'500'000);
  EXPECT_EQ(a.units_affordable(40'000), 37);
  EXPECT_EQ(a.units_affordable(0), std::numeric_limits<std::int64_t>::max());
  advance_ms(2);
  EXPECT_TRUE(a.exhausted());
  EXPECT_EQ(a.remaining_ns(), 0);
  EXPECT_EQ(a.units_affordable(40'000), 0);
  EXPECT_EQ(a.units_affordable(0), 0);
  a.note_cut();
  a.note_cut();  // once per allowance
  EXPECT_TRUE(a.cut());
  EXPECT_EQ(s.tracker_budget_cuts(), 1u);
  EXPECT_EQ(s.tracker_budget_cuts(0), 1u);
  auto b = s.tracker_slot(2);
  b.note_cut();
  EXPECT_EQ(s.tracker_budget_cuts(), 2u);
  EXPECT_EQ(s.tracker_budget_cuts(2), 1u);
  EXPECT_EQ(s.tracker_budget_cuts(1), 0u);
  s.end_frame();
}

TEST_F(BudgetSchedulerTest, AllowanceNeverOutlivesTheFrame) {
  rt::BudgetScheduler s({}, &fake_clock);
  s.begin_frame();
  advance_ms(64);
  auto a = s.tracker_slot(3);  // 6 ms asked, 2.67 ms of frame left
  EXPECT_EQ(a.deadline_ns(), s.frame_start_ns() + s.frame_budget_ns());
  EXPECT_EQ(a.remaining_ns(), 2'666'667);
  EXPECT_EQ(s.frame_remaining_ns(), 2'666'667);
}

TEST_F(BudgetSchedulerTest, ResetStatsKeepsConfig) {
  rt::BudgetScheduler s({}, &fake_clock);
  s.begin_frame();
  advance_ms(100);
  s.end_frame();
  s.tracker_slot(1).note_cut();
  s.reset_stats();
  EXPECT_EQ(s.frames(), 0u);
  EXPECT_EQ(s.deadline_misses(), 0u);
  EXPECT_EQ(s.tracker_budget_cuts(), 0u);
  EXPECT_EQ(s.frame_histogram().count(), 0u);
  EXPECT_EQ(s.frame_budget_ns(), 66'666'667);
}

TEST(BudgetSchedulerRealClock, NowIsMonotonic) {
  const auto a = rt::now_ns();
  const auto b = rt::now_ns();
  EXPECT_GE(b, a);
  EXPECT_GT(a, 0);
  rt::BudgetScheduler s;  // the real clock
  s.begin_frame();
  EXPECT_GE(s.frame_elapsed_ns(), 0);
  EXPECT_GE(s.end_frame(), 0);
}
