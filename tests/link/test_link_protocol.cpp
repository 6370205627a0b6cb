// The link's framing (ARCOS) and messages (protocol.hpp): the published
// ARCOS frames byte for byte, the line budget of a four-person SCORES frame,
// round trips, and a streaming decoder that survives any input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "rapport/drivers/link/arcos.hpp"
#include "rapport/drivers/link/protocol.hpp"

namespace {

using namespace rapport;
using namespace rapport::drivers::link;
using Bytes = std::vector<std::uint8_t>;

Bytes frame_of(std::uint8_t command, const Bytes& payload) {
  Bytes out(kMaxFrame);
  out.resize(arcos_encode(command, payload, out));
  return out;
}

struct Decoded {
  std::uint8_t command;
  Bytes payload;
  bool operator==(const Decoded&) const = default;
};
// For gtest's messages: "cmd:len".
[[maybe_unused]] void PrintTo(const Decoded& d, std::ostream* os) { *os << int(d.command) << ":" << d.payload.size(); }

// Feeds `in` in pieces of `chunk` bytes: the decoder must not care how the
// line splits its input.
// The fuzz test's messages: a command's payload is command % 41 bytes long,
// as each of protocol.hpp's commands has its own length.
bool test_length(const ArcosFrame& f) { return f.payload.size() == f.command % 41u; }
bool any(const ArcosFrame&) { return true; }

std::vector<Decoded> decode_all(ArcosDecoder& d, const Bytes& in, std::size_t chunk = 1,
                                bool (*accept)(const ArcosFrame&) = any) {
  std::vector<Decoded> out;
  for (std::size_t i = 0; i < in.size(); i += chunk) {
    const std::size_t n = std::min(chunk, in.size() - i);
    d.feed({in.data() + i, n}, accept, [&](const ArcosFrame& f) {
      out.push_back({f.command, Bytes(f.payload.begin(), f.payload.end())});
    });
  }
  return out;
}

void expect_bytes_accounted(const ArcosDecoder& d) {
  const ArcosCounters& c = d.counters();
  EXPECT_EQ(c.bytes, c.frame_bytes + c.garbage_bytes + d.pending());
}

hal::LinkFrame four_people() {
  hal::LinkFrame f;
  f.sequence = 0x12345;
  f.capture_wall_ns = 1'766'000'000'123'456'789;
  f.people.count = 4;
  for (int i = 0; i < 4; ++i) {
    hal::Person& p = f.people.person[i];
    p.id = 300 + i;  // wraps to 44 + i on the wire
    p.interest = 0.25f * static_cast<float>(i);
    p.human_response = 1.f - 0.2f * static_cast<float>(i);
    p.distance_m = 1.5f + static_cast<float>(i);
    p.angle_deg = -20.f + 13.3f * static_cast<float>(i);
  }
  return f;
}

}  // namespace

TEST(Arcos, ReproducesThePublishedSync0AndEnableFrames) {
  EXPECT_EQ(frame_of(0x00, {}), (Bytes{0xFA, 0xFB, 0x03, 0x00, 0x00, 0x00}));
  // ENABLE 1: command 4, argument type 0x3B (positive integer), 1 as int16 LE.
  EXPECT_EQ(frame_of(0x04, {0x3B, 0x01, 0x00}), (Bytes{0xFA, 0xFB, 0x06, 0x04, 0x3B, 0x01, 0x00, 0x05, 0x3B}));
  ArcosDecoder d;
  const Bytes enable{0xFA, 0xFB, 0x06, 0x04, 0x3B, 0x01, 0x00, 0x05, 0x3B};
  const auto got = decode_all(d, enable);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], (Decoded{0x04, {0x3B, 0x01, 0x00}}));
}

TEST(Arcos, ChecksumSumsBigEndianPairsAndXorsAnOddLastByte) {
  EXPECT_EQ(arcos_checksum(Bytes{0x12, 0x34, 0x56, 0x78}), 0x12 * 256 + 0x34 + 0x56 * 256 + 0x78);
  EXPECT_EQ(arcos_checksum(Bytes{0x12, 0x34, 0xF0}), (0x1234 ^ 0xF0));
  EXPECT_EQ(arcos_checksum(Bytes{0xFF, 0xFF, 0x00, 0x02}), 0x0001);  // modulo 2^16
  const Bytes too_long(kMaxCount - 2, 0);                            // count would be 201
  std::uint8_t out[kMaxFrame + 8];
  EXPECT_EQ(arcos_encode(1, too_long, out), 0u);
  EXPECT_EQ(arcos_encode(1, {}, std::span<std::uint8_t>(out, 5)), 0u);
}

TEST(Protocol, FourPersonScoresFitEightyPercentOf9600BaudAt15Hz) {
  const Scores s = to_scores(four_people());
  std::uint8_t payload[64];
  const std::size_t n = encode(s, payload);
  const std::size_t frame = n + kFrameOverhead;
  const double share = static_cast<double>(frame) * 15.0 / (9600.0 / 10.0);
  RecordProperty("scores_4_frame_bytes", static_cast<int>(frame));
  EXPECT_EQ(frame, 46u);
  EXPECT_LE(frame, 51u);
  EXPECT_LE(share, 0.80);
  // With the 2 Hz heartbeat the line still has room for the ACKs.
  std::uint8_t hb[16];
  EXPECT_LE((static_cast<double>(frame) * 15 + (encode(Heartbeat{}, hb) + kFrameOverhead) * 2.0) / 960.0, 0.80);
}

TEST(Protocol, ScoresRoundTripWithDocumentedScalesAndUnknowns) {
  hal::LinkFrame f = four_people();
  f.people.person[3].distance_m = NAN;
  f.people.person[3].interest = NAN;
  f.people.person[2].angle_deg = 100.f;  // saturates
  f.people.person[1].attention_demand = 0.5f;
  f.people.person[1].engagement = hal::Engagement::Engaged;
  f.people.person[1].head_motion = static_cast<std::int8_t>(hal::HeadGesture::Nodding);
  const Scores s = to_scores(f);
  std::uint8_t payload[64];
  const std::size_t n = encode(s, payload);
  EXPECT_EQ(payload[0], kVersion);
  Scores back;
  ASSERT_TRUE(decode({payload, n}, back));
  EXPECT_EQ(back.sequence, 0x2345);
  EXPECT_EQ(back.capture_ms, static_cast<std::uint32_t>(1'766'000'000'123ULL));
  ASSERT_EQ(back.count, 4);
  EXPECT_EQ(back.person[0].id, 44);
  EXPECT_EQ(back.person[1].interest, 63);  // 0.25 * 250 rounded
  EXPECT_NEAR(unit_from_wire(back.person[1].interest), 0.25f, 0.004f);
  EXPECT_EQ(back.person[0].human_response, 250);
  EXPECT_EQ(back.person[1].distance_mm, 2500);
  EXPECT_EQ(back.person[0].angle, -40);  // -20 deg in 0.5 deg steps
  EXPECT_EQ(back.person[2].angle, 127);
  EXPECT_EQ(back.person[3].distance_mm, kUnknownDistance);
  EXPECT_EQ(back.person[3].interest, kUnknownU8);
  EXPECT_TRUE(std::isnan(unit_from_wire(back.person[3].interest)));
  // Engagement goes as its ROS4HRI code.
  EXPECT_EQ(back.person[0].engagement, 0);  // UNKNOWN: hal::Person's default
  EXPECT_EQ(back.person[1].engagement, 3);
  // Head motion not analysed is unknown; a gesture goes as its code.
  EXPECT_EQ(back.person[0].head_motion, kUnknownNibble);
  EXPECT_EQ(back.person[1].head_motion, 2);
  EXPECT_EQ(back.person[0].attention_demand, 0);
  EXPECT_EQ(back.person[1].attention_demand, 125);
  // A wrong version, a short or a long payload is refused.
  payload[0] = kVersion + 1;
  EXPECT_FALSE(decode({payload, n}, back));
  payload[0] = kVersion;
  EXPECT_FALSE(decode({payload, n - 1}, back));
  EXPECT_FALSE(decode({payload, n + 1}, back));
}

TEST(Protocol, SummaryKeepsGhrAndTheMostSeenPeopleAndRequestsMapToTheDaemons) {
  hal::ActivitySummary a;
  a.number = hal::kActivityByName;
  a.duration_s = 1.25;
  a.people_total = 40;
  a.count = hal::kMaxSummaryPeople;
  for (int i = 0; i < a.count; ++i) {
    const double mean = 0.0137 * (i + 1);
    a.person[i] = {i, 65535 - i, mean * (65535 - i), mean, 0.3, 1.2, -0.1};
  }
  const ActivitySummary w = to_wire(a);
  EXPECT_EQ(w.activity, kActivityByName);
  EXPECT_EQ(w.duration_ds, 13);  // 12.5 rounded away from zero
  EXPECT_EQ(w.total, 40);
  for (int i = 0; i < w.count; ++i) {
    const double ghr = fine_unit_from_wire(w.person[i].mean) * w.person[i].samples;
    EXPECT_NEAR(ghr, a.person[i].ghr, w.person[i].samples * 8e-6) << i;
    EXPECT_EQ(w.person[i].max, 250);  // clamped into [0, 1]
    EXPECT_EQ(w.person[i].min, 0);
  }
  a.person[0].mean = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(to_wire(a).person[0].mean, kUnknownU16);

  Request q;
  q.command = Command::ActivityStart, q.tag = 5, q.activity = 12, q.name_len = 2;
  std::memcpy(q.name, "hi", 2);
  hal::ActivityRequest r;
  ASSERT_TRUE(to_activity_request(q, r));
  EXPECT_EQ(r.kind, hal::ActivityRequest::Kind::Start);
  EXPECT_EQ(r.number, 12);
  EXPECT_EQ(std::string(r.name, r.name_len), "hi");
  const Ack ack = to_ack(r, hal::RequestResult::Refused);
  EXPECT_EQ(ack.command, Command::ActivityStart);
  EXPECT_EQ(ack.tag, 5);
  EXPECT_EQ(ack.result, AckResult::Refused);
  q.command = Command::Ping;
  EXPECT_FALSE(to_activity_request(q, r));
}

TEST(Protocol, ControlMessagesRoundTrip) {
  std::uint8_t buf[kMaxPayload];
  Request start;
  start.command = Command::ActivityStart;
  start.tag = 9;
  start.activity = 3;
  start.name_len = 5;
  std::memcpy(start.name, "greet", 5);
  std::size_t n = encode(start, buf);
  EXPECT_EQ(n, 2u + 3u + 5u);
  Request q;
  ASSERT_TRUE(decode(Command::ActivityStart, {buf, n}, q));
  EXPECT_EQ(q.tag, 9);
  EXPECT_EQ(q.activity, 3);
  EXPECT_EQ(std::string(q.name, q.name_len), "greet");
  EXPECT_FALSE(decode(Command::ActivityStart, {buf, n - 1}, q));  // name cut short
  EXPECT_FALSE(decode(Command::Scores, {buf, n}, q));             // not a request
  buf[4] = kMaxActivityName + 1;                                  // name length impossible
  EXPECT_FALSE(decode(Command::ActivityStart, {buf, n}, q));

  Ack a{Command::ActivityStop, 77, AckResult::Busy}, b;
  n = encode(a, buf);
  ASSERT_TRUE(decode({buf, n}, b));
  EXPECT_EQ(b.command, Command::ActivityStop);
  EXPECT_EQ(b.tag, 77);
  EXPECT_EQ(b.result, AckResult::Busy);

  ActivitySummary s, t;
  s.activity = 2, s.duration_ds = 600, s.count = kMaxSummaryPeople, s.total = 11;
  for (int i = 0; i < kMaxSummaryPeople; ++i) s.person[i] = {static_cast<std::uint8_t>(i + 1), 900, 40000, 20, 200, 10};
  n = encode(s, buf);
  EXPECT_EQ(n, kMaxPayload);
  ASSERT_TRUE(decode({buf, n}, t));
  EXPECT_EQ(t.total, 11);
  EXPECT_EQ(t.person[7].id, 8);
  EXPECT_EQ(t.person[7].samples, 900);
  EXPECT_EQ(t.person[7].mean, 40000);
  EXPECT_EQ(t.person[7].max, 200);
  EXPECT_LE(n + 3, kMaxCount);
  buf[6] = 7;  // fewer people in the activity than listed
  EXPECT_FALSE(decode({buf, n}, t));

  Heartbeat h{LinkDaemonState::Stalled, 0xDEADBEEF, 7, 8}, g;
  n = encode(h, buf);
  ASSERT_TRUE(decode({buf, n}, g));
  EXPECT_EQ(g.state, LinkDaemonState::Stalled);
  EXPECT_EQ(g.last_sequence, 0xDEADBEEFu);
  buf[1] = 9;  // no such state
  EXPECT_FALSE(decode({buf, n}, g));
}

// MOTION (0x33): version, tag, moving, as drivers/link/PROTOCOL.md lays it
// out; a moving byte other than 0 or 1 is malformed, so the framing
// rescans it and the good MOTION behind it is still found.
TEST(Protocol, MotionRoundTripsAndRefusesAnyOtherMovingByte) {
  std::uint8_t buf[kMaxPayload];
  Request m;
  m.command = Command::Motion, m.tag = 21, m.moving = true;
  std::size_t n = encode(m, buf);
  ASSERT_EQ(n, kMotionBytes);
  EXPECT_EQ(Bytes(buf, buf + n), (Bytes{1, 21, 1}));
  Request q;
  ASSERT_TRUE(decode(Command::Motion, {buf, n}, q));
  EXPECT_EQ(q.command, Command::Motion);
  EXPECT_EQ(q.tag, 21);
  EXPECT_TRUE(q.moving);
  m.moving = false, m.tag = 22;
  n = encode(m, buf);
  EXPECT_EQ(Bytes(buf, buf + n), (Bytes{1, 22, 0}));
  q.moving = true;
  ASSERT_TRUE(decode(Command::Motion, {buf, n}, q));
  EXPECT_FALSE(q.moving);
  EXPECT_TRUE(well_formed(0x33, Bytes{1, 22, 0}));

  for (const int bad : {2, 3, 0x80, 0xFF})
    EXPECT_FALSE(well_formed(0x33, Bytes{1, 23, static_cast<std::uint8_t>(bad)})) << bad;
  EXPECT_FALSE(well_formed(0x33, Bytes{1, 23}));        // no moving byte
  EXPECT_FALSE(well_formed(0x33, Bytes{1, 23, 1, 0}));  // one too many
  EXPECT_FALSE(well_formed(0x33, Bytes{2, 23, 1}));     // another version
  EXPECT_FALSE(decode(Command::Motion, Bytes{1, 23, 2}, q));

  // The daemon's request, and the ACK of its answer.
  m.moving = true, m.tag = 24;
  hal::ActivityRequest r;
  ASSERT_TRUE(to_activity_request(m, r));
  EXPECT_EQ(r.kind, hal::ActivityRequest::Kind::Motion);
  EXPECT_TRUE(r.moving);
  EXPECT_EQ(r.tag, 24);
  const Ack ack = to_ack(r, hal::RequestResult::Done);
  EXPECT_EQ(ack.command, Command::Motion);
  EXPECT_EQ(ack.tag, 24);
  EXPECT_EQ(ack.result, AckResult::Ok);
  n = encode(ack, buf);
  EXPECT_EQ(Bytes(buf, buf + n), (Bytes{1, 0x33, 24, 0}));
  EXPECT_EQ(to_request(Command::Motion), hal::LinkAck::Request::Motion);
  EXPECT_STREQ(hal::to_string(hal::LinkAck::Request::Motion), "motion");
  // An activity's stop is still a stop, not a motion.
  hal::ActivityRequest stop;
  stop.kind = hal::ActivityRequest::Kind::Stop;
  EXPECT_EQ(to_ack(stop, hal::RequestResult::Done).command, Command::ActivityStop);

  // On the line: a malformed MOTION is refused by the framing (counted as a
  // bad message), the good one after it is taken.
  const Bytes bad = frame_of(0x33, {1, 25, 2}), good = frame_of(0x33, {1, 26, 0});
  Bytes line(bad);
  line.insert(line.end(), good.begin(), good.end());
  ArcosDecoder d;
  const auto got = decode_all(d, line, 1, [](const ArcosFrame& f) { return well_formed(f.command, f.payload); });
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], (Decoded{0x33, {1, 26, 0}}));
  EXPECT_EQ(d.counters().bad_message, 1u);
  expect_bytes_accounted(d);
}

TEST(ArcosDecoder, ResynchronisesAfterGarbageAndCountsEveryError) {
  const Bytes good = frame_of(0x30, {1, 2, 3, 4, 5});
  Bytes bad_sum = good;
  bad_sum.back() ^= 1;
  Bytes line{0x00, 0xFA, 0x12, 0xFA};  // garbage ending in a false start
  line.insert(line.end(), good.begin(), good.end());
  line.insert(line.end(), {0xFA, 0xFB, 0x02});  // count too small
  line.insert(line.end(), good.begin(), good.end());
  line.insert(line.end(), {0xFA, 0xFB, 0xC9});  // count 201: too large
  line.insert(line.end(), bad_sum.begin(), bad_sum.end());
  line.insert(line.end(), {0xFA, 0xFB, 0x20, 0x01});  // a truncated frame swallows the next
  line.insert(line.end(), good.begin(), good.end());
  line.insert(line.end(), 24, 0x00);  // the line goes on, so the truncated frame ends
  for (std::size_t chunk : {1u, 3u, 64u, 1000u}) {
    ArcosDecoder d;
    const auto got = decode_all(d, line, chunk);
    ASSERT_EQ(got.size(), 3u) << "chunk " << chunk;
    for (const Decoded& g : got) EXPECT_EQ(g, (Decoded{0x30, {1, 2, 3, 4, 5}}));
    const ArcosCounters& c = d.counters();
    EXPECT_EQ(c.bad_count, 2u);
    // The corrupt checksum, and the truncated frame's, which ends inside the good one.
    EXPECT_EQ(c.bad_checksum, 2u);
    EXPECT_EQ(c.frames, 3u);
    EXPECT_GT(c.garbage_bytes, 0u);
    expect_bytes_accounted(d);
  }
}

// A frame that lost its last checksum byte, 0xFA, to a line glitch, then a
// good frame: the next header's 0xFA completes the first, which is then
// taken (its command and payload are intact), and still starts the second.
TEST(ArcosDecoder, AByteSharedByAChecksumAndTheNextHeaderServesBoth) {
  Bytes payload{0, 0, 0, 0};
  Bytes first;
  for (std::uint8_t p = 0;; ++p) {  // a payload whose checksum ends in 0xFA
    payload[3] = p;
    first = frame_of(0x40, payload);
    if (first.back() == 0xFA) break;
  }
  const Bytes second = frame_of(0x41, {7, 8});
  Bytes line(first.begin(), first.end() - 1);
  line.insert(line.end(), second.begin(), second.end());
  ArcosDecoder d;
  const auto got = decode_all(d, line);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], (Decoded{0x40, payload}));
  EXPECT_EQ(got[1], (Decoded{0x41, {7, 8}}));
  expect_bytes_accounted(d);
  EXPECT_EQ(d.counters().frame_bytes, line.size());
  // The same bytes intact, and a frame after: nothing is found twice.
  line = first;
  line.insert(line.end(), second.begin(), second.end());
  ArcosDecoder e;
  EXPECT_EQ(decode_all(e, line, 2).size(), 2u);
  expect_bytes_accounted(e);
}

// Random bytes and damaged frames between good ones, many seeds: each good
// frame sent intact comes out, in order, and nothing else does. A 16-bit
// checksum lets a random candidate through now and then: over seeds 1..20000
// (about 1.2 million damaged frames and garbage runs) three were, each with
// its checksum and its command's length matching by chance (seeds 9410,
// 9512, 19890). The real messages add the version byte to the odds.
TEST(ArcosDecoder, FuzzGoodFramesSurviveAnyNeighbours) {
  for (std::uint32_t seed = 1; seed <= 2000; ++seed) {
    std::mt19937 rng(seed);
    auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    Bytes line;
    std::vector<Decoded> sent;
    std::uint64_t damaged_with_header = 0;
    for (int k = 0; k < 60; ++k) {
      const auto command = static_cast<std::uint8_t>(uniform(0, 255));
      Bytes payload(command % 41u);
      for (auto& b : payload) b = static_cast<std::uint8_t>(uniform(0, 255));
      Bytes f = frame_of(command, payload);
      switch (uniform(0, 3)) {
        case 0: {  // random bytes, often with a header in them
          const int n = uniform(1, 30);
          for (int i = 0; i < n; ++i) line.push_back(static_cast<std::uint8_t>(uniform(0, 255)));
          if (uniform(0, 1)) line.insert(line.end(), {kSync0, kSync1});
          break;
        }
        case 1: {  // one payload or checksum byte changed: always caught
          f[static_cast<std::size_t>(uniform(3, static_cast<int>(f.size()) - 1))] ^=
              static_cast<std::uint8_t>(uniform(1, 255));
          line.insert(line.end(), f.begin(), f.end());
          ++damaged_with_header;
          continue;
        }
        case 2: {  // cut short inside the frame (a lost checksum byte: the test below)
          line.insert(line.end(), f.begin(), f.begin() + uniform(3, static_cast<int>(f.size()) - 3));
          continue;
        }
        default: break;
      }
      line.insert(line.end(), f.begin(), f.end());
      sent.push_back({command, payload});
    }
    // The line goes on, so a candidate still open at the end completes and
    // fails: good frames, which must come out too.
    for (std::uint8_t k = 0; k < 6; ++k) {
      const Decoded pad{static_cast<std::uint8_t>(40 + 41 * (k % 4)), Bytes(40, k)};
      const Bytes f = frame_of(pad.command, pad.payload);
      line.insert(line.end(), f.begin(), f.end());
      sent.push_back(pad);
    }
    ArcosDecoder d;
    const auto got = decode_all(d, line, static_cast<std::size_t>(uniform(1, 97)), test_length);
    EXPECT_EQ(got, sent) << "seed " << seed;
    const ArcosCounters& c = d.counters();
    EXPECT_EQ(c.frames, sent.size()) << "seed " << seed;
    EXPECT_EQ(c.bytes, line.size());
    EXPECT_GE(c.bad_checksum + c.bad_count + c.bad_message, damaged_with_header) << "seed " << seed;
    expect_bytes_accounted(d);
  }
}
