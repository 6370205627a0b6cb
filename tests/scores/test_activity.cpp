// An activity's GHR (perception/scores/activity.hpp, thesis Eq. 5.8-5.9):
// the sums per person, the people it can hold, its names and life cycle.
#include <gtest/gtest.h>

#include <cmath>

#include "rapport/perception/scores/activity.hpp"
#include "rapport/realtime/alloc_counter.hpp"

using rapport::hal::People;
using rapport::perception::scores::Activity;
using rapport::perception::scores::kMaxActivityPeople;

namespace {

People one(int id, float hr) {
  People p;
  p.count = 1;
  p.person[0].id = id;
  p.person[0].human_response = hr;
  return p;
}

}  // namespace

TEST(Activity, GhrIsTheSumOfHrOverThePersonsFrames) {
  Activity a;
  ASSERT_TRUE(a.start("quiz", 10, 0));
  a.add(one(3, 0.1f));
  a.add(one(3, 0.5f));
  a.add(People{});  // nobody this frame: a frame of the activity, no person's
  a.add(one(3, 0.9f));
  ASSERT_TRUE(a.stop(14, 0));
  EXPECT_EQ(a.frames(), 4);
  ASSERT_EQ(a.people().size(), 1u);
  const auto& s = a.people()[0];
  EXPECT_EQ(s.frames, 3);
  EXPECT_NEAR(s.ghr, 1.5, 1e-6);
  EXPECT_NEAR(s.mean(), 0.5, 1e-6);
  EXPECT_NEAR(s.sd(), std::sqrt((0.16 + 0.0 + 0.16) / 3.0), 1e-6);
  EXPECT_NEAR(s.max, 0.9, 1e-6);
  EXPECT_NEAR(s.min, 0.1, 1e-6);
  a.add(one(3, 1.f));  // stopped: not counted
  EXPECT_EQ(a.people()[0].frames, 3);
}

TEST(Activity, NamesAndLifeCycle) {
  Activity a;
  EXPECT_FALSE(a.started());
  EXPECT_FALSE(a.stop(1, 0));
  EXPECT_FALSE(a.start("", 1, 0));
  EXPECT_FALSE(a.start(std::string(33, 'x'), 1, 0));
  EXPECT_FALSE(a.start("tab\there", 1, 0));
  ASSERT_TRUE(a.start("greeting", 1, 0));
  EXPECT_FALSE(a.start("other", 2, 0));  // one at a time
  ASSERT_TRUE(a.stop(3, 0));
  EXPECT_EQ(a.name(), "greeting");  // the summary stays until the next start
  a.add(one(1, 0.5f));
  ASSERT_TRUE(a.start("game", 4, 0));
  EXPECT_EQ(a.frames(), 0);
  EXPECT_TRUE(a.people().empty());
}

TEST(Activity, NewcomersBeyondItsCapacityAreCountedNotLost) {
  Activity a;
  ASSERT_TRUE(a.start("crowd", 0, 0));
  rapport::realtime::AllocationScope scope;
  for (int id = 1; id <= kMaxActivityPeople + 5; ++id) a.add(one(id, 0.5f));
  a.add(one(1, std::nanf("")));  // a NaN counts as 0, never poisons the sums
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(a.people().size(), static_cast<std::size_t>(kMaxActivityPeople));
  EXPECT_EQ(a.overflow(), 5);
  EXPECT_EQ(a.people()[0].frames, 2);
  EXPECT_NEAR(a.people()[0].ghr, 0.5, 1e-6);
  EXPECT_NEAR(a.people()[0].min, 0.0, 1e-6);
}
