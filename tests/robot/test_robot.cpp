// rapport-robot's decoding of what the robot sends (serial bytes, CAN
// frames) and its encoding of the controller's requests. The robot's side
// here is the link's own encoders; the frames on the line are checked
// against the specification by tests/link.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "controller.hpp"
#include "rapport/drivers/link/can/can_layout.hpp"
#include "render.hpp"

namespace {

using namespace rapport;
using namespace rapport::robot;
namespace dl = rapport::drivers::link;

std::vector<std::uint8_t> framed(dl::Command c, std::span<const std::uint8_t> payload) {
  std::vector<std::uint8_t> out(dl::kMaxFrame);
  out.resize(dl::arcos_encode(static_cast<std::uint8_t>(c), payload, out));
  return out;
}

dl::Scores scores_of(std::uint16_t sequence, int people) {
  dl::Scores s;
  s.sequence = sequence;
  s.capture_ms = 123456;
  s.count = static_cast<std::uint8_t>(people);
  for (int i = 0; i < people; ++i) {
    s.person[i].id = static_cast<std::uint8_t>(10 + i);
    s.person[i].interest = 200;
    s.person[i].human_response = 100;
    s.person[i].engagement = 3;
    s.person[i].head_motion = 2;
    s.person[i].distance_mm = 1500;
    s.person[i].angle = -20;
  }
  return s;
}

}  // namespace

TEST(RobotSerial, DecodesEveryMessageInAnySplitAndSkipsGarbage) {
  std::vector<std::uint8_t> line = {0x00, 0xFA, 0x13};  // garbage first
  std::uint8_t p[dl::kMaxPayload];
  auto add = [&](dl::Command c, std::size_t n) {
    const auto f = framed(c, {p, n});
    line.insert(line.end(), f.begin(), f.end());
  };
  add(dl::Command::Scores, dl::encode(scores_of(7, 2), p));
  add(dl::Command::Heartbeat, dl::encode(dl::Heartbeat{dl::LinkDaemonState::Running, 70000, 3, 4}, p));
  dl::ActivitySummary a;
  a.activity = 21, a.duration_ds = 35, a.count = 1, a.total = 2;
  a.person[0] = {10, 40, 32767, 25, 200, 50};
  add(dl::Command::ActivitySummary, dl::encode(a, p));
  add(dl::Command::Ack, dl::encode(dl::Ack{dl::Command::ActivityStop, 9, dl::AckResult::Refused}, p));
  SerialReceiver rx;
  std::vector<Message> got;
  for (const std::uint8_t b : line) rx.feed({&b, 1}, [&](const Message& m) { got.push_back(m); });  // byte by byte
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].command, dl::Command::Scores);
  EXPECT_EQ(got[0].scores.count, 2);
  EXPECT_EQ(got[1].heartbeat.last_sequence, 70000u);
  EXPECT_EQ(got[2].summary.person[0].samples, 40);
  EXPECT_EQ(got[3].ack.result, dl::AckResult::Refused);
  EXPECT_EQ(rx.framing().garbage_bytes, 3u);

  const auto j = to_json(got[0]);
  EXPECT_EQ(j["class"], "SCORES");
  EXPECT_EQ(j["people"][1]["id"], 11);
  EXPECT_DOUBLE_EQ(j["people"][0]["interest"].get<double>(), 0.8);
  EXPECT_EQ(j["people"][0]["engagement"], "ENGAGED");
  EXPECT_EQ(j["people"][0]["head_motion"], "nodding");
  EXPECT_DOUBLE_EQ(j["people"][0]["distance_m"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j["people"][0]["angle_deg"].get<double>(), -10.0);
  const auto s = to_json(got[2]);
  EXPECT_EQ(s["class"], "ACTIVITY_SUMMARY");
  EXPECT_EQ(s["activity"], 21);
  EXPECT_NEAR(s["people"][0]["ghr"].get<double>(), 40 * 0.5, 1e-3);  // mean x samples
  EXPECT_EQ(to_json(got[3]).dump(), R"({"class":"ACK","request":"ACTIVITY_STOP","tag":9,"result":"refused"})");
  EXPECT_NE(to_text(got[0]).find("#10"), std::string::npos) << to_text(got[0]);
}

TEST(RobotCan, ReassemblesScoresAndSummariesAndFlagsMissingPersonFrames) {
  constexpr std::uint32_t base = 0x240;
  CanReceiver rx(base);
  std::vector<Message> got;
  const MessageSink sink = [&](const Message& m) { got.push_back(m); };
  can_frame f[1 + dl::kMaxSummaryPeople];
  std::size_t n = dl::can_encode(scores_of(5, 3), base, std::span<can_frame, 1 + hal::kMaxPeople>(f, 5));
  ASSERT_EQ(n, 4u);
  for (std::size_t i = 0; i < n; ++i) rx.feed(f[i], sink);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_FALSE(got[0].incomplete);
  EXPECT_EQ(got[0].scores.count, 3);
  EXPECT_EQ(got[0].scores.person[2].id, 12);
  // The second person frame is lost: the next header closes it, incomplete.
  n = dl::can_encode(scores_of(6, 3), base, std::span<can_frame, 1 + hal::kMaxPeople>(f, 5));
  rx.feed(f[0], sink);
  rx.feed(f[1], sink);
  rx.feed(f[3], sink);  // out of order: malformed, not person 1
  n = dl::can_encode(scores_of(7, 0), base, std::span<can_frame, 1 + hal::kMaxPeople>(f, 5));
  rx.feed(f[0], sink);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_TRUE(got[1].incomplete);
  EXPECT_EQ(got[1].scores.count, 1);
  EXPECT_EQ(got[2].scores.sequence, 7);
  EXPECT_EQ(rx.counters().incomplete, 1u);
  EXPECT_EQ(rx.counters().malformed, 1u);

  dl::ActivitySummary a;
  a.activity = dl::kActivityByName, a.duration_ds = 600, a.count = 2, a.total = 5;
  a.person[0] = {1, 900, 65534, 0, 250, 250};
  a.person[1] = {2, 800, 0, 0, 0, 0};
  n = dl::can_encode(a, base, f);
  ASSERT_EQ(n, 3u);
  for (std::size_t i = 0; i < n; ++i) rx.feed(f[i], sink);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[3].command, dl::Command::ActivitySummary);
  EXPECT_EQ(got[3].summary.total, 5);
  EXPECT_EQ(got[3].summary.person[1].samples, 800);
  EXPECT_TRUE(to_json(got[3])["activity"].is_null());

  rx.feed(dl::can_encode(dl::Heartbeat{dl::LinkDaemonState::Stalled, 99, 300, 2}, base), sink);
  ASSERT_EQ(got.size(), 5u);
  EXPECT_EQ(got[4].heartbeat.state, dl::LinkDaemonState::Stalled);
  EXPECT_EQ(got[4].heartbeat.dropped, 300 % 256);                                        // CAN carries the low byte
  can_frame foreign = dl::can_make_frame(base + 0x11, std::vector<std::uint8_t>{1, 2});  // a request: not the robot's
  rx.feed(foreign, sink);
  EXPECT_EQ(got.size(), 5u);
}

TEST(RobotRequests, ParsesCommandsAndEncodesThemForEitherLink) {
  auto r = parse_request({"activity", "start", "greeting"}, 4);
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r.value().command, dl::Command::ActivityStart);
  EXPECT_EQ(r.value().activity, dl::kActivityByName);
  EXPECT_EQ(std::string(r.value().name, r.value().name_len), "greeting");
  // As PROTOCOL.md frames it: FA FB, count, id 0x31, version, tag, number, length, name, checksum.
  const auto bytes = serial_frame(r.value());
  ASSERT_EQ(bytes.size(), 6u + 5u + 8u);
  EXPECT_EQ(bytes[0], 0xFA);
  EXPECT_EQ(bytes[2], bytes.size() - 3);
  EXPECT_EQ(bytes[3], 0x31);
  EXPECT_EQ(bytes[5], 4);  // tag
  EXPECT_FALSE(can_request_frame(r.value(), 0x300)) << "8 bytes of name do not fit a CAN frame";

  r = parse_request({"activity", "start", "12"}, 5);
  ASSERT_TRUE(r);
  EXPECT_EQ(r.value().activity, 12);
  EXPECT_EQ(r.value().name_len, 0);
  auto f = can_request_frame(r.value(), 0x300);
  ASSERT_TRUE(f);
  EXPECT_EQ(f.value().can_id, 0x311u);
  EXPECT_EQ(f.value().can_dlc, 5);

  ASSERT_TRUE(parse_request({"ping"}, 1));
  ASSERT_TRUE(parse_request({"activity", "stop"}, 1));

  // MOTION: FA FB, count 6, id 0x33, version, tag, moving, checksum; on CAN
  // base + 0x13, DLC 3.
  r = parse_request({"motion", "start"}, 6);
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r.value().command, dl::Command::Motion);
  EXPECT_TRUE(r.value().moving);
  const auto motion = serial_frame(r.value());
  ASSERT_EQ(motion.size(), 9u);
  EXPECT_EQ(std::vector<std::uint8_t>(motion.begin(), motion.begin() + 7),
            (std::vector<std::uint8_t>{0xFA, 0xFB, 6, 0x33, 1, 6, 1}));
  r = parse_request({"motion", "stop"}, 7);
  ASSERT_TRUE(r) << r.message();
  EXPECT_FALSE(r.value().moving);
  f = can_request_frame(r.value(), 0x300);
  ASSERT_TRUE(f);
  EXPECT_EQ(f.value().can_id, 0x313u);
  ASSERT_EQ(f.value().can_dlc, 3);
  EXPECT_EQ(f.value().data[0], 1);
  EXPECT_EQ(f.value().data[1], 7);
  EXPECT_EQ(f.value().data[2], 0);
  Message ack;
  ack.command = dl::Command::Ack;
  ack.ack = {dl::Command::Motion, 7, dl::AckResult::Ok};
  EXPECT_EQ(to_json(ack)["request"], "MOTION");
  EXPECT_NE(to_text(ack).find("MOTION tag 7: ok"), std::string::npos) << to_text(ack);

  for (const std::vector<std::string>& bad :
       std::vector<std::vector<std::string>>{{},
                                             {"activity"},
                                             {"activity", "start"},
                                             {"activity", "start", "65535"},
                                             {"activity", "start", "a-name-far-too-long"},
                                             {"motion"},
                                             {"motion", "go"},
                                             {"motion", "start", "now"},
                                             {"jump"}})
    EXPECT_FALSE(parse_request(bad, 1)) << (bad.empty() ? "" : bad[0]);
}
