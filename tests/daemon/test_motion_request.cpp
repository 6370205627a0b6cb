// The robot's motion as both ways in tell it (daemon/src/motion_request.cpp):
// ?MOTION's arguments and the controller's MOTION set the same flag, and a
// change is logged once with where it came from.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "motion_request.hpp"

namespace {

using namespace rapport;
using namespace rapport::daemon;

struct Pipeline {
  bool moving = false;
  int sets = 0;
  std::vector<std::string> logged;
  StatusServerOptions options() {
    StatusServerOptions o;
    o.set_moving = [this](bool m) {
      moving = m;
      ++sets;
    };
    o.moving = [this] { return moving; };
    o.log_notice = [this](const std::string& line) { logged.push_back(line); };
    return o;
  }
};

hal::ActivityRequest motion(bool moving) {
  hal::ActivityRequest r;
  r.kind = hal::ActivityRequest::Kind::Motion;
  r.tag = 9;
  r.moving = moving;
  return r;
}

}  // namespace

TEST(MotionRequest, TheLinksMotionSetsTheFlagAndLogsEachChangeAsTheLinks) {
  Pipeline p;
  const StatusServerOptions o = p.options();
  EXPECT_EQ(serve_link_motion(o, motion(true)), hal::RequestResult::Done);
  EXPECT_TRUE(p.moving);
  EXPECT_EQ(serve_link_motion(o, motion(true)), hal::RequestResult::Done);  // already so: no second line
  EXPECT_EQ(serve_link_motion(o, motion(false)), hal::RequestResult::Done);
  EXPECT_FALSE(p.moving);
  EXPECT_EQ(p.sets, 3);
  ASSERT_EQ(p.logged.size(), 2u);
  EXPECT_EQ(p.logged[0], "motion: the robot moves (robot link): detection on the near field");
  EXPECT_EQ(p.logged[1], "motion: the robot stopped (robot link): relearning the background");
}

TEST(MotionRequest, TheSocketsMotionLogsTheSameLineAsTheSockets) {
  Pipeline p;
  const StatusServerOptions o = p.options();
  const auto reply = serve_motion(o, R"({"moving":true})", perception::ForegroundKind::Background);
  EXPECT_EQ(reply.dump(), R"({"class":"MOTION","moving":true,"foreground":"background"})");
  EXPECT_EQ(serve_motion(o, R"({"moving":"yes"})", perception::ForegroundKind::NearField)["class"], "ERROR");
  EXPECT_TRUE(p.moving);  // the bad request changed nothing
  EXPECT_EQ(serve_motion(o, "", perception::ForegroundKind::NearField).dump(),
            R"({"class":"MOTION","moving":true,"foreground":"near_field"})");
  // The link's stop after the socket's start: one state, two ways in.
  EXPECT_EQ(serve_link_motion(o, motion(false)), hal::RequestResult::Done);
  EXPECT_EQ(serve_motion(o, "", perception::ForegroundKind::NearField)["moving"], false);
  ASSERT_EQ(p.logged.size(), 2u);
  EXPECT_EQ(p.logged[0], "motion: the robot moves (status socket): detection on the near field");
  EXPECT_EQ(p.logged[1], "motion: the robot stopped (robot link): relearning the background");
}

TEST(MotionRequest, WithoutAPipelineTheLinksMotionIsRefusedAndTheSocketsAnError) {
  std::vector<std::string> logged;
  StatusServerOptions o;
  o.log_notice = [&](const std::string& line) { logged.push_back(line); };
  EXPECT_EQ(serve_link_motion(o, motion(true)), hal::RequestResult::Refused);
  EXPECT_EQ(serve_motion(o, R"({"moving":true})", perception::ForegroundKind::Background)["class"], "ERROR");
  ASSERT_EQ(logged.size(), 1u);
  EXPECT_NE(logged[0].find("refused"), std::string::npos) << logged[0];
}
