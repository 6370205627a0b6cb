// ?ACTIVITY on a real socket (daemon/PROTOCOL.md): start, stop and show, and
// every frame report the status thread drains summed into each person's
// GHR while an activity runs; and ?EXPLAIN on the last frame's people. The
// server runs in a thread beside the test.
#include <algorithm>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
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
  const auto ask = [&](const std::string& req) { return c->ask(req); };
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

namespace {

// The robot link's side, as the link thread is: the controller's requests
// in, the daemon's answers and summaries out.
class FakePort final : public ActivityPort {
 public:
  void request(rapport::hal::ActivityRequest r) {
    const std::lock_guard<std::mutex> lock(m_);
    in_.push_back(r);
  }
  bool take_request(rapport::hal::ActivityRequest& out) noexcept override {
    const std::lock_guard<std::mutex> lock(m_);
    if (in_.empty()) return false;
    out = in_.front();
    in_.erase(in_.begin());
    return true;
  }
  void answer(const rapport::hal::ActivityRequest& r, rapport::hal::RequestResult result) noexcept override {
    const std::lock_guard<std::mutex> lock(m_);
    answers_.emplace_back(r.tag, result);
  }
  bool send_summary(const rapport::hal::ActivitySummary& s) noexcept override {
    const std::lock_guard<std::mutex> lock(m_);
    summaries_.push_back(s);
    return true;
  }
  std::vector<std::pair<std::uint8_t, rapport::hal::RequestResult>> answers() {
    const std::lock_guard<std::mutex> lock(m_);
    return answers_;
  }
  std::vector<rapport::hal::ActivitySummary> summaries() {
    const std::lock_guard<std::mutex> lock(m_);
    return summaries_;
  }

 private:
  std::mutex m_;
  std::vector<rapport::hal::ActivityRequest> in_;
  std::vector<std::pair<std::uint8_t, rapport::hal::RequestResult>> answers_;
  std::vector<rapport::hal::ActivitySummary> summaries_;
};

rapport::hal::ActivityRequest link_request(std::uint8_t tag, bool start, std::uint16_t number = 0xFFFF,
                                           const std::string& name = "") {
  rapport::hal::ActivityRequest r;
  r.kind = start ? rapport::hal::ActivityRequest::Kind::Start : rapport::hal::ActivityRequest::Kind::Stop;
  r.tag = tag;
  r.number = number;
  r.name_len = static_cast<std::uint8_t>(name.size());
  std::copy(name.begin(), name.end(), r.name);
  return r;
}

}  // namespace

TEST(StatusActivity, TheRobotControllerStartsAndStopsTheSameActivityAndGetsEverySummary) {
  using rapport::hal::RequestResult;
  TempDir dir;
  FakePipeline pipe;
  FakePort port;
  const std::string path = dir.file("status.sock");
  StatusServerOptions o = options(path);
  o.activity_port = &port;
  ServerThread srv(pipe, std::move(o));
  const rapport::Status st = srv.start();
  ASSERT_TRUE(st) << st.message();
  RawClient c(path);
  ASSERT_TRUE(c.connected());
  ASSERT_TRUE(c.json());  // VERSION
  const auto ask = [&](const std::string& req) { return c.ask(req); };
  const auto answered = [&](std::size_t n) {
    for (int i = 0; i < 500 && port.answers().size() < n; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return port.answers().size() == n;
  };

  const std::int64_t t0 = 1'797'106'669'000'000'000LL;
  pipe.push(make_report(1, t0, 1));
  ASSERT_TRUE(pipe.wait_drained());
  port.request(link_request(1, true, 3));  // by number alone
  ASSERT_TRUE(answered(1));
  EXPECT_EQ(port.answers()[0], std::make_pair(std::uint8_t{1}, RequestResult::Done));
  EXPECT_EQ(ask("?ACTIVITY;")["name"], "activity-3");
  port.request(link_request(2, true, 0xFFFF, "wave"));  // one at a time
  ASSERT_TRUE(answered(2));
  EXPECT_EQ(port.answers()[1].second, RequestResult::Refused);
  for (int i = 1; i <= 3; ++i) {
    auto r = make_report(static_cast<std::uint64_t>(1 + i), t0 + i * 100'000'000LL, 2);
    r.people.person[0].human_response = 0.25f * static_cast<float>(i);
    r.people.person[1].human_response = 0.5f;
    pipe.push(r);
  }
  ASSERT_TRUE(pipe.wait_drained());
  // Stopped on the socket: the controller gets the summary too.
  const auto done = ask(R"(?ACTIVITY={"stop":true};)");
  ASSERT_EQ(done["people"].size(), 2u);
  auto sums = port.summaries();
  ASSERT_EQ(sums.size(), 1u);
  EXPECT_EQ(sums[0].number, 3);
  EXPECT_NEAR(sums[0].duration_s, 0.3, 1e-9);
  ASSERT_EQ(sums[0].count, 2);
  EXPECT_EQ(sums[0].people_total, 2);
  for (int i = 0; i < 2; ++i) {
    const auto& want = done["people"][static_cast<std::size_t>(i)];
    const auto& got = sums[0].person[i];
    EXPECT_EQ(got.id, want["id"]);
    EXPECT_EQ(got.frames, want["frames"]);
    EXPECT_NEAR(got.ghr, want["ghr"].get<double>(), 1e-3);
    EXPECT_NEAR(got.mean, want["mean"].get<double>(), 1e-3);
    EXPECT_NEAR(got.sd, want["sd"].get<double>(), 1e-3);
    EXPECT_NEAR(got.max, want["max"].get<double>(), 1e-3);
    EXPECT_NEAR(got.min, want["min"].get<double>(), 1e-3);
  }
  port.request(link_request(3, false));  // nothing runs
  ASSERT_TRUE(answered(3));
  EXPECT_EQ(port.answers()[2].second, RequestResult::Refused);

  // Started on the socket, stopped by the controller: by name, no number.
  EXPECT_EQ(ask(R"(?ACTIVITY={"start":"greeting"};)")["active"], true);
  pipe.push(make_report(5, t0 + 4 * 100'000'000LL, 1));
  ASSERT_TRUE(pipe.wait_drained());
  port.request(link_request(4, false));
  ASSERT_TRUE(answered(4));
  EXPECT_EQ(port.answers()[3].second, RequestResult::Done);
  EXPECT_EQ(ask("?ACTIVITY;")["active"], false);
  sums = port.summaries();
  ASSERT_EQ(sums.size(), 2u);
  EXPECT_EQ(sums[1].number, 0xFFFF);
  EXPECT_EQ(sums[1].person[0].frames, 1);

  port.request(link_request(5, true, 0xFFFF,
                            std::string("b\x01"
                                        "d",
                                        3)));  // not printable
  ASSERT_TRUE(answered(5));
  EXPECT_EQ(port.answers()[4].second, RequestResult::Refused);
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
  const auto ask = [&](const std::string& req) { return c.ask(req); };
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

// ?MOTION tells the pipeline that the robot moves and reads it back; the
// reply names the foreground the last frame used; bad arguments change
// nothing; each change is logged once.
TEST(StatusMotion, TellsThePipelineAndReadsItBack) {
  TempDir dir;
  FakePipeline pipe;
  const std::string path = dir.file("status.sock");
  std::atomic<bool> moving{false};
  std::atomic<int> sets{0};
  std::mutex m;
  std::vector<std::string> logged;
  StatusServerOptions o = options(path);
  o.set_moving = [&](bool v) {
    moving.store(v);
    ++sets;
  };
  o.moving = [&] { return moving.load(); };
  o.log_notice = [&](const std::string& line) {
    const std::lock_guard<std::mutex> lock(m);
    logged.push_back(line);
  };
  StatusSnapshot s{};
  s.detection.foreground = rapport::perception::ForegroundKind::Background;
  pipe.set(s);
  ServerThread srv(pipe, std::move(o));
  const rapport::Status st = srv.start();
  ASSERT_TRUE(st) << st.message();
  RawClient c(path);
  ASSERT_TRUE(c.connected());
  ASSERT_TRUE(c.json());  // VERSION
  EXPECT_EQ(c.ask("?MOTION;").dump(), R"({"class":"MOTION","moving":false,"foreground":"background"})");
  EXPECT_EQ(c.ask(R"(?MOTION={"moving":true};)")["moving"], true);
  EXPECT_TRUE(moving.load());
  EXPECT_EQ(c.ask(R"(?MOTION={"moving":true};)")["moving"], true);  // again: no second log line
  for (const char* bad : {R"(?MOTION={"moving":1};)", R"(?MOTION={"move":false};)",
                          R"(?MOTION={"moving":false,"x":1};)", "?MOTION=[false];", "?MOTION={;"}) {
    const auto r = c.ask(bad);
    EXPECT_EQ(r["class"], "ERROR") << bad << " -> " << r.dump();
  }
  EXPECT_TRUE(moving.load());
  EXPECT_EQ(c.ask(R"(?MOTION={"moving":false};)")["moving"], false);
  EXPECT_FALSE(moving.load());
  EXPECT_EQ(sets.load(), 3);
  const std::lock_guard<std::mutex> lock(m);
  ASSERT_EQ(logged.size(), 2u);
  EXPECT_NE(logged[0].find("moves"), std::string::npos);
  EXPECT_NE(logged[1].find("stopped"), std::string::npos);
}

TEST(StatusMotion, WithoutAPipelineItIsAnError) {
  TempDir dir;
  FakePipeline pipe;
  const std::string path = dir.file("status.sock");
  ServerThread srv(pipe, options(path));
  ASSERT_TRUE(srv.start());
  RawClient c(path);
  ASSERT_TRUE(c.connected());
  ASSERT_TRUE(c.json());
  EXPECT_EQ(c.ask("?MOTION;")["class"], "ERROR");
}
