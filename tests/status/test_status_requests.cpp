// ?ACTIVITY on a real socket (daemon/PROTOCOL.md): start, stop and show, and
// every frame report the status thread drains summed into each person's
// GHR while an activity runs; and ?EXPLAIN on the last frame's people. The
// server runs in a thread beside the test.
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "rapport/hal/person.hpp"
#include "status_test_util.hpp"

using namespace status_test;
using namespace rapport::daemon;

TEST(StatusActivity, SumsEveryReportedFramesHumanResponseIntoGhr) {
  TempDir dir;
  FakePipeline pipe;
  const std::string path = dir.file("status.sock");
  std::mutex m;
  std::vector<std::string> logged;
  StatusServerOptions o = options(path);
  o.log_notice = [&](const std::string& line) {
    const std::lock_guard<std::mutex> lock(m);
    logged.push_back(line);
  };
  ServerThread srv(pipe, std::move(o));
  const rapport::Status st = srv.start();
  ASSERT_TRUE(st) << st.message();
  auto c = std::make_unique<RawClient>(path);
  ASSERT_TRUE(c->connected());
  ASSERT_TRUE(c->json());  // VERSION
  const auto ask = [&](const std::string& req) {
    c->send(req);
    auto j = c->json();
    EXPECT_TRUE(j) << req;
    return j ? *j : ojson();
  };
  EXPECT_EQ(ask("?ACTIVITY;").dump(), R"({"class":"ACTIVITY","active":false,"name":null})");
  EXPECT_EQ(ask(R"(?ACTIVITY={"stop":true};)")["class"], "ERROR");
  for (const char* bad : {R"(?ACTIVITY={"start":5};)", R"(?ACTIVITY={"start":""};)",
                          R"(?ACTIVITY={"start":"a","stop":true};)", R"(?ACTIVITY={"stop":false};)", "?ACTIVITY=[1];"})
    EXPECT_EQ(ask(bad)["class"], "ERROR") << bad;

  const std::int64_t t0 = 1'797'106'669'000'000'000LL;
  pipe.push(make_report(1, t0, 2));  // before the start: not counted
  ASSERT_TRUE(pipe.wait_drained());
  const auto started = ask(R"(?ACTIVITY={"start":"greeting"};)");
  EXPECT_EQ(started["active"], true);
  EXPECT_EQ(started["name"], "greeting");
  EXPECT_EQ(started["start_sequence"], 1);
  EXPECT_EQ(ask(R"(?ACTIVITY={"start":"again"};)")["class"], "ERROR");  // one at a time
  for (int i = 1; i <= 4; ++i) {
    auto r = make_report(static_cast<std::uint64_t>(1 + i), t0 + i * 66'666'667LL, 2);
    r.people.person[0].human_response = 0.2f * static_cast<float>(i);
    pipe.push(r);
  }
  ASSERT_TRUE(pipe.wait_drained());
  const auto done = ask(R"(?ACTIVITY={"stop":true};)");
  EXPECT_EQ(done["active"], false);
  EXPECT_EQ(done["frames"], 4);
  EXPECT_EQ(done["stop_sequence"], 5);
  ASSERT_EQ(done["people"].size(), 2u);
  const auto& p1 = done["people"][0];
  EXPECT_EQ(p1["id"], 1);
  EXPECT_EQ(p1["frames"], 4);
  EXPECT_NEAR(p1["ghr"].get<double>(), 2.0, 1e-3);  // 0.2 + 0.4 + 0.6 + 0.8
  EXPECT_NEAR(p1["mean"].get<double>(), 0.5, 1e-3);
  EXPECT_NEAR(p1["sd"].get<double>(), 0.224, 1e-3);
  EXPECT_NEAR(p1["max"].get<double>(), 0.8, 1e-3);
  EXPECT_NEAR(p1["min"].get<double>(), 0.2, 1e-3);
  EXPECT_NEAR(done["people"][1]["sd"].get<double>(), 0.0, 1e-9);

  pipe.push(make_report(6, t0 + 5 * 66'666'667LL, 2));  // after the stop: not counted
  ASSERT_TRUE(pipe.wait_drained());
  EXPECT_EQ(ask("?ACTIVITY;")["frames"], 4);
  const std::lock_guard<std::mutex> lock(m);
  ASSERT_GE(logged.size(), 4u);  // start, summary, one line per person
  EXPECT_NE(logged[1].find("activity 'greeting' ended: 4 frames"), std::string::npos) << logged[1];
  EXPECT_NE(logged[2].find("person 1: 4 frames, GHR 2.000"), std::string::npos) << logged[2];
}

TEST(StatusExplain, EachSystemsInputsFiredRulesAndOutputsForOnePerson) {
  TempDir dir;
  FakePipeline pipe;
  const std::string path = dir.file("status.sock");
  StatusSnapshot s;
  s.sequence = 77;
  s.people.count = 1;
  rapport::hal::Person& p = s.people.person[0];
  p.id = 5;
  p.distance_m = 2.5f;
  p.angle_deg = 4.f;
  p.attention = 1.f;
  p.average_frontal_face = 0.9f;
  p.average_smile = 0.2f;
  p.arms_information = 0.5f;
  p.arms[0].raised = 1.f;
  pipe.set(s);
  ServerThread srv(pipe, options(path));
  const rapport::Status st = srv.start();
  ASSERT_TRUE(st) << st.message();
  RawClient c(path);
  ASSERT_TRUE(c.connected());
  ASSERT_TRUE(c.json());  // VERSION
  const auto ask = [&](const std::string& req) {
    c.send(req);
    auto j = c.json();
    EXPECT_TRUE(j) << req;
    return j ? *j : ojson();
  };
  EXPECT_EQ(ask("?EXPLAIN;")["class"], "ERROR");
  EXPECT_EQ(ask(R"(?EXPLAIN={"id":"five"};)")["class"], "ERROR");
  const auto missing = ask(R"(?EXPLAIN={"id":6};)");
  EXPECT_EQ(missing["class"], "ERROR");
  EXPECT_NE(missing["message"].get<std::string>().find("no person 6"), std::string::npos) << missing.dump();

  const auto e = ask(R"(?EXPLAIN={"id":5};)");
  ASSERT_EQ(e["class"], "EXPLAIN") << e.dump();
  EXPECT_EQ(e["id"], 5);
  EXPECT_EQ(e["sequence"], 77);
  std::vector<std::string> names;
  for (const auto& sys : e["systems"]) names.push_back(sys["name"]);
  // No head motion analysed yet: no HeadMotion.
  EXPECT_EQ(names, (std::vector<std::string>{"Interest", "FLFS1", "FLFS2", "SLFS", "RAP", "RAM"}));
  const auto& interest = e["systems"][0];
  EXPECT_DOUBLE_EQ(interest["inputs"]["Attention"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(interest["inputs"]["Distance"].get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(interest["inputs"]["Angle"].get<double>(), 4.0);
  ASSERT_FALSE(interest["fired"].empty());
  for (const auto& r : interest["fired"]) EXPECT_GT(r["strength"].get<double>(), 0.0);
  const double out = interest["outputs"]["Interest"].get<double>();
  EXPECT_GT(out, 0.5);  // looking at the robot from 2.5 m, nearly ahead
  const auto& rap = e["systems"][4];
  EXPECT_DOUBLE_EQ(rap["inputs"]["RaisedArm"].get<double>(), 1.0);  // the static raised arm
  EXPECT_DOUBLE_EQ(e["systems"][1]["inputs"]["ArmsInformationFuzzy"].get<double>(), 0.5);

  s.people.person[0].head_motion = static_cast<std::int8_t>(rapport::hal::HeadGesture::Nodding);
  s.people.person[0].head_motion_hm = 0.9f;
  pipe.set(s);
  const auto h = ask(R"(?EXPLAIN={"id":5};)");
  ASSERT_EQ(h["systems"].size(), 7u);
  EXPECT_EQ(h["systems"][6]["name"], "HeadMotion");
  EXPECT_NEAR(h["systems"][6]["outputs"]["NoddingDegree"].get<double>(), 0.8, 1e-3);  // (0.9 - 0.5) / 0.5
}
