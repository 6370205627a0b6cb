// The serial link through the real protocol on a pseudo-terminal: the daemon
// side is the driver from the link table (configured by TOML, run by the
// daemon's LinkThread), the controller side is the pty master
// (controller_side.hpp), decoded from the specification.
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "controller_side.hpp"
#include "eventually.hpp"
#include "link_thread.hpp"
#include "rapport/daemon/config.hpp"
#include "rapport/daemon/drivers.hpp"
#include "rapport/drivers/link/serial/serial_link.hpp"
#include "rapport/hal/clock.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace {

using namespace rapport;
using namespace rapport::test;
using namespace std::chrono_literals;

// The link as the daemon builds it: parsed from [link.serial], from the table.
std::unique_ptr<hal::RobotLink> make_serial(const std::string& device, int baud = 9600) {
  const std::string toml = "[link]\nkind = \"serial\"\nretry_s = 0.1\n[link.serial]\ndevice = \"" + device +
                           "\"\nbaud = " + std::to_string(baud) + "\nparity = \"none\"\n";
  auto config = daemon::parse_config(toml, "test.toml");
  EXPECT_TRUE(config) << config.message();
  auto link = daemon::make_link(config.value());
  EXPECT_TRUE(link) << link.message();
  return std::move(link.value());
}

hal::LinkFrame frame(std::uint64_t sequence, int people) {
  hal::LinkFrame f;
  f.sequence = sequence;
  f.capture_wall_ns = static_cast<std::int64_t>(sequence) * 66'666'667 + 1'000'000'000'000;
  f.people.count = people;
  for (int i = 0; i < people; ++i) {
    f.people.person[i].id = i + 1;
    f.people.person[i].interest = 0.2f * static_cast<float>(i);
    f.people.person[i].human_response = 0.5f;
    f.people.person[i].distance_m = 2.f + static_cast<float>(i);
    f.people.person[i].angle_deg = -10.f;
  }
  return f;
}

// Reads the line, servicing the link first when one is given, until it has
// carried `want` messages of `id` (added to `got`).
bool await_messages(Pty& pty, drivers::link::SerialLink* link, std::uint8_t id, std::vector<Msg>& got,
                    std::size_t want) {
  return eventually([&] {
    if (link) {
      EXPECT_TRUE(link->service());
    }
    auto m = only(pty.read(5ms), id);
    got.insert(got.end(), m.begin(), m.end());
    return got.size() >= want;
  });
}

drivers::link::SerialOptions on(const Pty& pty) {
  drivers::link::SerialOptions o;
  o.device = pty.device();
  return o;
}

}  // namespace

TEST(SerialLink, PublishesEveryFrameAndHeartbeatsAt2HzOnAPty) {
  Pty pty;
  auto owned = make_serial(pty.device());
  auto* serial = dynamic_cast<drivers::link::SerialLink*>(owned.get());
  ASSERT_NE(serial, nullptr);
  daemon::LinkThread thread(std::move(owned), 0.1);
  thread.start();
  ASSERT_TRUE(eventually([&] { return thread.counters().state == daemon::LinkState::Up; }));
  const auto t0 = Clock::now();
  std::vector<Msg> got;
  for (std::uint64_t s = 1; s <= 30; ++s) {  // 2 s at 15 Hz, four people
    ASSERT_TRUE(thread.offer(frame(65530 + s, 4)));
    const auto next = t0 + s * 66667us;
    auto more = pty.read(next - Clock::now());
    got.insert(got.end(), more.begin(), more.end());
  }
  auto tail = pty.read(200ms);
  got.insert(got.end(), tail.begin(), tail.end());
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();

  const auto scores = only(got, kScores);
  ASSERT_EQ(scores.size(), 30u);  // at 9600 baud nothing is decimated
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const Bytes& p = scores[i].payload;
    ASSERT_EQ(p.size(), 8u + 4 * 8u);
    EXPECT_EQ(p[0], 1);                                // version
    EXPECT_EQ(le16(p, 1), (65531 + i) & 0xFFFF) << i;  // sequence wraps at 2^16
    EXPECT_EQ(le32(p, 3), static_cast<std::uint32_t>((65531 + i) * 66'666'667ULL / 1'000'000 + 1'000'000));
    EXPECT_EQ(p[7], 4);                                          // people
    EXPECT_EQ(p[8 + 8 * 2 + 0], 3);                              // third person: id
    EXPECT_EQ(p[8 + 8 * 2 + 1], 100);                            // interest 0.4 * 250
    EXPECT_EQ(p[8 + 8 * 2 + 2], 125);                            // HR 0.5
    EXPECT_EQ(p[8 + 8 * 2 + 3], 0);                              // attention demand: no arms seen
    EXPECT_EQ(p[8 + 8 * 2 + 4], 0x0F);                           // engagement UNKNOWN, head motion not analysed
    EXPECT_EQ(le16(p, 8 + 8 * 2 + 5), 4000u);                    // 4 m in mm
    EXPECT_EQ(static_cast<std::int8_t>(p[8 + 8 * 2 + 7]), -20);  // -10 deg in 0.5 deg
  }
  const auto beats = only(got, kHeartbeat);
  // One at open, then every 500 ms.
  EXPECT_GE(beats.size(), static_cast<std::size_t>(elapsed * 2) - 1);
  EXPECT_LE(beats.size(), static_cast<std::size_t>(elapsed * 2) + 2);
  for (std::size_t i = 1; i + 1 < beats.size(); ++i) {
    const double dt = std::chrono::duration<double>(beats[i + 1].at - beats[i].at).count();
    EXPECT_NEAR(dt, 0.5, 0.1) << i;
  }
  ASSERT_FALSE(beats.empty());
  EXPECT_EQ(beats.back().payload.size(), 10u);
  EXPECT_EQ(beats.back().payload[1], 1);  // running
  EXPECT_EQ(le32(beats.back().payload, 2), 65560u);
  // On the line: 46 bytes per SCORES frame, within 80% of 960 bytes/s.
  EXPECT_LE(static_cast<double>(pty.total_bytes()) / elapsed, 0.8 * 960);

  // The pipeline goes quiet: heartbeats go on, and say so.
  const auto quiet = only(pty.read(1600ms), kHeartbeat);
  ASSERT_GE(quiet.size(), 2u);
  EXPECT_EQ(quiet.back().payload[1], 2);  // stalled
  thread.request_stop();
  thread.join();
  const auto last = only(pty.read(200ms), kHeartbeat);
  ASSERT_FALSE(last.empty());
  EXPECT_EQ(last.back().payload[1], 3);  // stopping
  const auto c = serial->counters();
  EXPECT_EQ(c.scores_sent, 30u);
  EXPECT_EQ(c.scores_decimated + c.scores_tx_full, 0u);
}

TEST(SerialLink, SaysWhenEachScoresWasWrittenWhole) {
  Pty pty;
  drivers::link::SerialLink link(on(pty));
  ASSERT_TRUE(link.open());
  std::int64_t captured = 0, written = 0;
  EXPECT_FALSE(link.next_written(captured, written));
  for (std::int64_t i = 1; i <= 3; ++i) {
    hal::LinkFrame f;
    f.sequence = static_cast<std::uint64_t>(i);
    f.capture_wall_ns = hal::wall_ns() - 5'000'000 * i;
    const std::int64_t before = hal::wall_ns();
    ASSERT_TRUE(link.publish(f));
    ASSERT_TRUE(link.next_written(captured, written)) << i;
    EXPECT_EQ(captured, f.capture_wall_ns);
    EXPECT_GE(written, before);
    EXPECT_LE(written, hal::wall_ns());
  }
  EXPECT_FALSE(link.next_written(captured, written));
  EXPECT_EQ(only(pty.read(100ms), kScores).size(), 3u);
}

TEST(SerialLink, AnswersBusyWhenTheDaemonHasNotTakenItsRequestsAndSendsSummaries) {
  Pty pty;
  drivers::link::SerialLink link(on(pty));
  ASSERT_TRUE(link.open());
  // More stops than the link keeps for the daemon between two of its calls.
  Bytes line;
  for (std::uint8_t tag = 1; tag <= 6; ++tag) {
    const Bytes stop = spec_frame(kStop, {1, tag});
    line.insert(line.end(), stop.begin(), stop.end());
  }
  pty.write(line);
  std::vector<Msg> acks;
  ASSERT_TRUE(await_messages(pty, &link, kAck, acks, 2));
  ASSERT_EQ(acks.size(), 2u);  // the two the link had no room for, at once
  EXPECT_EQ(acks[0].payload, (Bytes{1, kStop, 5, 2}));
  EXPECT_EQ(acks[1].payload, (Bytes{1, kStop, 6, 2}));
  EXPECT_EQ(link.counters().requests_busy, 2u);
  hal::ActivityRequest r;
  for (std::uint8_t tag = 1; tag <= 4; ++tag) {
    ASSERT_TRUE(link.next_request(r));
    EXPECT_EQ(r.tag, tag);
  }
  EXPECT_FALSE(link.next_request(r));

  // A summary of ten people carries the eight with the most frames.
  hal::ActivitySummary s;
  s.number = 7;
  s.duration_s = 12.34;
  s.people_total = 10;
  s.count = hal::kMaxSummaryPeople;
  for (int i = 0; i < s.count; ++i) {
    const double mean = 0.1 * i + 0.01234;
    s.person[i] = {300 + i, 1000 - i, mean * (1000 - i), mean, 0.05, 0.9, 0.02};
  }
  ASSERT_TRUE(link.send_summary(s));
  std::vector<Msg> sums;
  ASSERT_TRUE(await_messages(pty, nullptr, kSummary, sums, 1));
  ASSERT_EQ(sums.size(), 1u);
  const Bytes& p = sums[0].payload;
  // As drivers/link/PROTOCOL.md lays it out: 7 + 8 x count bytes.
  ASSERT_EQ(p.size(), 7u + 8u * 8u);
  EXPECT_EQ(p[0], 1);
  EXPECT_EQ(le16(p, 1), 7u);
  EXPECT_EQ(le16(p, 3), 123u);  // 0.1 s
  EXPECT_EQ(p[5], 8);
  EXPECT_EQ(p[6], 10);
  for (int i = 0; i < 8; ++i) {
    const std::size_t at = 7 + 8 * static_cast<std::size_t>(i);
    EXPECT_EQ(p[at], (300 + i) % 256);
    EXPECT_EQ(le16(p, at + 1), static_cast<unsigned>(1000 - i));
    // GHR = mean x samples, to the fine scale's precision.
    const double ghr = le16(p, at + 3) / 65534.0 * le16(p, at + 1);
    EXPECT_NEAR(ghr, s.person[i].ghr, le16(p, at + 1) * 8e-6) << i;
    EXPECT_EQ(p[at + 5], 13);   // sd 0.05 x 250 = 12.5, rounded away
    EXPECT_EQ(p[at + 6], 225);  // max
    EXPECT_EQ(p[at + 7], 5);    // min
  }
  EXPECT_EQ(link.counters().summaries_sent, 1u);
}

TEST(SerialLink, AcknowledgesRequestsAndCountsBadInputByKind) {
  Pty pty;
  drivers::link::SerialLink link(on(pty));
  ASSERT_TRUE(link.open());
  Bytes line = spec_frame(kPing, {1, 11});
  line.insert(line.end(), {0x00, 0x13, 0xFA, 0x99});  // garbage
  const Bytes start = spec_frame(kStart, {1, 12, 0xFF, 0xFF, 5, 'g', 'r', 'e', 'e', 't'});
  line.insert(line.end(), start.begin(), start.end());
  Bytes corrupt = spec_frame(kPing, {1, 99});
  corrupt[5] ^= 0x40;  // checksum no longer matches
  line.insert(line.end(), corrupt.begin(), corrupt.end());
  line.insert(line.end(), {0xFA, 0xFB, 0x01});  // impossible count
  const Bytes stop = spec_frame(kStop, {1, 13});
  line.insert(line.end(), stop.begin(), stop.end());
  const Bytes unknown = spec_frame(0x77, {1, 14});
  line.insert(line.end(), unknown.begin(), unknown.end());
  const Bytes old_version = spec_frame(kPing, {0, 15});
  line.insert(line.end(), old_version.begin(), old_version.end());
  pty.write(line);

  std::vector<Msg> acks;
  ASSERT_TRUE(await_messages(pty, &link, kAck, acks, 1));
  // The ping is the link's to answer; the activities are the daemon's.
  hal::ActivityRequest start_req, stop_req, none;
  ASSERT_TRUE(link.next_request(start_req));
  ASSERT_TRUE(link.next_request(stop_req));
  EXPECT_FALSE(link.next_request(none));
  EXPECT_EQ(start_req.kind, hal::ActivityRequest::Kind::Start);
  EXPECT_EQ(start_req.tag, 12);
  EXPECT_EQ(start_req.number, hal::kActivityByName);
  EXPECT_EQ(std::string(start_req.name, start_req.name_len), "greet");
  EXPECT_EQ(stop_req.kind, hal::ActivityRequest::Kind::Stop);
  EXPECT_EQ(stop_req.tag, 13);
  ASSERT_TRUE(link.answer(start_req, hal::RequestResult::Done));
  ASSERT_TRUE(link.answer(stop_req, hal::RequestResult::Refused));
  ASSERT_TRUE(await_messages(pty, nullptr, kAck, acks, 3));
  ASSERT_EQ(acks.size(), 3u);
  // version, request id, the request's tag, result (0 ok, 1 refused, 2 busy)
  EXPECT_EQ(acks[0].payload, (Bytes{1, kPing, 11, 0}));
  EXPECT_EQ(acks[1].payload, (Bytes{1, kStart, 12, 0}));
  EXPECT_EQ(acks[2].payload, (Bytes{1, kStop, 13, 1}));
  const auto c = link.counters();
  EXPECT_EQ(c.pings, 1u);
  EXPECT_EQ(c.activity_starts, 1u);
  EXPECT_EQ(c.activity_stops, 1u);
  EXPECT_EQ(c.acks_sent, 3u);
  EXPECT_EQ(c.unknown_commands, 1u);
  EXPECT_EQ(c.rx.bad_message, 1u);  // the PING of version 0
  EXPECT_EQ(c.rx.bad_checksum, 1u);
  EXPECT_EQ(c.rx.bad_count, 1u);
  EXPECT_EQ(c.rx.frames, 4u);
  EXPECT_EQ(c.rx.bytes, line.size());
  EXPECT_EQ(c.rx.bytes, c.rx.frame_bytes + c.rx.garbage_bytes);
  // The heartbeat reports the rejected input: 3 by the framing, 1 unknown.
  std::this_thread::sleep_for(510ms);
  ASSERT_TRUE(link.service());
  const auto beats = only(pty.read(100ms), kHeartbeat);
  ASSERT_FALSE(beats.empty());
  EXPECT_EQ(le16(beats.back().payload, 8), 4u);
}

// MOTION is the daemon's, as the activities are: the link hands it over
// with its `moving` and sends the daemon's answer. A moving byte other than
// 0 or 1, or a MOTION of the wrong length, is malformed: no request, no ACK,
// counted.
TEST(SerialLink, HandsMotionToTheDaemonAndRejectsAnyOtherMovingByte) {
  Pty pty;
  drivers::link::SerialLink link(on(pty));
  ASSERT_TRUE(link.open());
  Bytes line;
  for (const Bytes& payload :
       {Bytes{1, 31, 1}, Bytes{1, 32, 2}, Bytes{1, 33, 0xFF}, Bytes{1, 34}, Bytes{1, 35, 1, 0}, Bytes{1, 36, 0}}) {
    const Bytes f = spec_frame(kMotion, payload);
    line.insert(line.end(), f.begin(), f.end());
  }
  pty.write(line);
  hal::ActivityRequest moves, stops, none;
  ASSERT_TRUE(eventually([&] {
    EXPECT_TRUE(link.service());
    return link.counters().rx.bytes == line.size();
  }));
  ASSERT_TRUE(link.next_request(moves));
  ASSERT_TRUE(link.next_request(stops));
  EXPECT_FALSE(link.next_request(none));
  EXPECT_EQ(moves.kind, hal::ActivityRequest::Kind::Motion);
  EXPECT_EQ(moves.tag, 31);
  EXPECT_TRUE(moves.moving);
  EXPECT_EQ(stops.kind, hal::ActivityRequest::Kind::Motion);
  EXPECT_EQ(stops.tag, 36);
  EXPECT_FALSE(stops.moving);
  // Nothing is answered before the daemon answers.
  EXPECT_TRUE(only(pty.read(50ms), kAck).empty());
  ASSERT_TRUE(link.answer(moves, hal::RequestResult::Done));
  ASSERT_TRUE(link.answer(stops, hal::RequestResult::Busy));
  std::vector<Msg> acks;
  ASSERT_TRUE(await_messages(pty, nullptr, kAck, acks, 2));
  ASSERT_EQ(acks.size(), 2u);
  EXPECT_EQ(acks[0].payload, (Bytes{1, kMotion, 31, 0}));
  EXPECT_EQ(acks[1].payload, (Bytes{1, kMotion, 36, 2}));
  hal::LinkAck last;
  ASSERT_TRUE(link.last_ack(last));
  EXPECT_EQ(last.request, hal::LinkAck::Request::Motion);
  EXPECT_EQ(last.tag, 36);
  EXPECT_EQ(last.result, hal::RequestResult::Busy);
  const auto c = link.counters();
  EXPECT_EQ(c.motions, 2u);
  EXPECT_EQ(c.activity_starts + c.activity_stops + c.pings, 0u);
  EXPECT_EQ(c.rx.bad_message, 4u);  // moving 2, moving 255, too short, too long
  EXPECT_EQ(c.unknown_commands, 0u);
  EXPECT_EQ(c.rx.frames, 2u);
  EXPECT_EQ(c.rx.bytes, c.rx.frame_bytes + c.rx.garbage_bytes);
  std::size_t k = 0;
  std::array<hal::LinkCounter, hal::kMaxLinkCounters> reported{};
  const std::size_t n = link.report_counters(reported);
  for (std::size_t i = 0; i < n; ++i)
    if (std::string_view(reported[i].name) == "motions") k = reported[i].value;
  EXPECT_EQ(k, 2u);
}

TEST(SerialLink, DecimatesAndCountsWhereTheBaudIsTooSlowAndNeverAllocates) {
  Pty pty;
  auto link = make_serial(pty.device(), 1200);  // 120 bytes/s: about 2 SCORES/s fit
  ASSERT_TRUE(link->open());
  auto* serial = dynamic_cast<drivers::link::SerialLink*>(link.get());
  const auto t0 = Clock::now();
  std::uint64_t allocations = 0;
  for (std::uint64_t s = 1; s <= 45; ++s) {
    const hal::LinkFrame f = frame(s, 4);
    realtime::AllocationScope scope;
    ASSERT_TRUE(link->publish(f));
    allocations += scope.count();
    (void)pty.read(t0 + s * 66667us - Clock::now());
  }
  (void)pty.read(100ms);
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(allocations, 0u);
  const auto c = serial->counters();
  EXPECT_EQ(c.scores_sent + c.scores_decimated + c.scores_tx_full, 45u);
  EXPECT_GT(c.scores_decimated, 30u);
  EXPECT_GT(c.scores_sent, 3u);
  EXPECT_EQ(c.scores_tx_full, 0u);  // decimation keeps the line from backing up
  // Within the budget, give or take the one burst the bucket starts with.
  EXPECT_LE(static_cast<double>(pty.total_bytes()), 0.8 * 120 * elapsed + 128 + 46);
}

TEST(SerialLink, OpenFailuresSayWhatWentWrong) {
  drivers::link::SerialOptions o;
  o.device = "/nonexistent/ttyUSB9";
  drivers::link::SerialLink missing(o);
  Status s = missing.open();
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("/nonexistent/ttyUSB9: open: No such file or directory"), std::string::npos)
      << s.message();
  o.device = "/dev/null";
  drivers::link::SerialLink not_tty(o);
  s = not_tty.open();
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("/dev/null: not a terminal"), std::string::npos) << s.message();
}

TEST(SerialLink, DeviceVanishingIsAClearErrorAndTheRetryReopensIt) {
  {
    Pty pty;
    drivers::link::SerialLink link(on(pty));
    ASSERT_TRUE(link.open());
    pty.close_master();
    const Status s = link.publish(frame(1, 1));
    ASSERT_FALSE(s);
    EXPECT_NE(s.message().find(pty.device() + ": hang-up: the device went away"), std::string::npos) << s.message();
  }
  Pty pty;
  daemon::LinkThread thread(make_serial(pty.device()), 0.1);
  thread.start();
  ASSERT_TRUE(eventually([&] { return thread.counters().state == daemon::LinkState::Up; }));
  ASSERT_TRUE(thread.offer(frame(1, 2)));
  ASSERT_EQ(only(pty.read(1s, 2), kScores).size(), 1u);
  pty.close_master();  // the adapter is unplugged
  ASSERT_TRUE(eventually([&] { return thread.counters().state == daemon::LinkState::Down; }));
  EXPECT_GE(thread.counters().errors, 1u);
  std::this_thread::sleep_for(300ms);  // a few failed reopens: the device is gone
  pty.reopen();                        // plugged in again
  const auto back = Clock::now();
  ASSERT_TRUE(eventually([&] { return thread.counters().state == daemon::LinkState::Up; }));
  EXPECT_LT(Clock::now() - back, 1s);
  EXPECT_EQ(thread.counters().opens, 2u);
  ASSERT_TRUE(thread.offer(frame(2, 2)));
  const auto scores = only(pty.read(1s, 2), kScores);
  ASSERT_EQ(scores.size(), 1u);
  EXPECT_EQ(le16(scores[0].payload, 1), 2u);
}
