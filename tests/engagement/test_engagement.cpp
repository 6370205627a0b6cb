// The engagement level (perception/engagement): ROS4HRI's states moved by
// the windowed mean of +-1 votes, with a separate threshold for every way
// back so that the level does not flicker.
#include <gtest/gtest.h>

#include "rapport/perception/engagement/engagement_cue.hpp"
#include "rapport/realtime/alloc_counter.hpp"

using rapport::hal::Engagement;
using rapport::perception::engagement::EngagementCue;
using rapport::perception::engagement::EngagementLevel;

namespace {

EngagementLevel window_of(int frames) {
  EngagementLevel e;
  e.set_window(frames);
  e.reset();
  return e;
}

}  // namespace

TEST(Engagement, UnknownUntilHalfAWindowThenDisengagedWhileUninterested) {
  EngagementLevel e = window_of(10);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(e.update(false), Engagement::Unknown);
  EXPECT_EQ(e.update(false), Engagement::Disengaged);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(e.update(false), Engagement::Disengaged);
  EXPECT_DOUBLE_EQ(e.value(), -1.0);
}

TEST(Engagement, RisesThroughEngagingAndFallsThroughDisengaging) {
  EngagementLevel e = window_of(10);
  for (int i = 0; i < 10; ++i) e.update(false);
  std::vector<Engagement> seen;
  for (int i = 0; i < 12; ++i) {
    const Engagement l = e.update(true);
    if (seen.empty() || seen.back() != l) seen.push_back(l);
  }
  EXPECT_EQ(seen, (std::vector<Engagement>{Engagement::Disengaged, Engagement::Engaging, Engagement::Engaged}));
  seen.clear();
  for (int i = 0; i < 12; ++i) {
    const Engagement l = e.update(false);
    if (seen.empty() || seen.back() != l) seen.push_back(l);
  }
  EXPECT_EQ(seen, (std::vector<Engagement>{Engagement::Engaged, Engagement::Disengaging, Engagement::Disengaged}));
}

TEST(Engagement, AnInterestHoveringAtAThresholdDoesNotFlicker) {
  // Three votes in four engaged: v = 0.5 +- one vote, right at ENGAGED's
  // threshold, for a long time.
  EngagementLevel e = window_of(12);
  for (int i = 0; i < 24; ++i) e.update(true);
  ASSERT_EQ(e.level(), Engagement::Engaged);
  int changes = 0;
  Engagement last = e.level();
  for (int i = 0; i < 300; ++i) {
    const Engagement l = e.update(i % 4 != 0);
    changes += l != last ? 1 : 0;
    last = l;
  }
  EXPECT_EQ(changes, 0);
  // A person half engaged, half not, hovering at v = 0, settles too.
  changes = 0;
  for (int i = 0; i < 300; ++i) {
    const Engagement l = e.update(i % 2 == 0);
    changes += l != last ? 1 : 0;
    last = l;
  }
  EXPECT_LE(changes, 2);
}

TEST(Engagement, TheCueVotesOnHighInterestAndForgetsOnStart) {
  EngagementCue cue;
  rapport::perception::cues::CueSetup setup;
  setup.fps = 15.0;
  ASSERT_TRUE(cue.init(setup));
  rapport::hal::Person out;
  rapport::perception::cues::CuePerson p;
  p.slot = 2;
  p.out = &out;
  out.interest = 0.8f;  // High
  rapport::realtime::AllocationScope scope;
  for (int i = 0; i < 30; ++i) {
    cue.process({}, p);
    cue.report(2, out);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(out.engagement, Engagement::Engaged);
  EXPECT_FLOAT_EQ(out.engagement_value, 1.f);
  cue.start(2);
  cue.report(2, out);
  EXPECT_EQ(out.engagement, Engagement::Unknown);
  out.interest = 0.6f;  // Medium: not engaged
  for (int i = 0; i < 15; ++i) {
    cue.process({}, p);
    cue.report(2, out);
  }
  EXPECT_EQ(out.engagement, Engagement::Disengaged);
}
