// The SocketCAN link over a socket pair of struct can_frame records
// (can_bus.hpp): the frames decoded by the test from drivers/link/PROTOCOL.md
// ("CAN framing"), not by the driver's code; requests, malformed frames,
// error frames, bus-off and reopening through the daemon's LinkThread; the
// [link.can] options as the daemon parses them; and a real CAN_RAW socket
// where the kernel has one.
#include <linux/can/error.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <system_error>
#include <thread>

#include "can_bus.hpp"
#include "eventually.hpp"
#include "link_thread.hpp"
#include "rapport/daemon/config.hpp"
#include "rapport/daemon/drivers.hpp"
#include "rapport/drivers/link/can/can_link.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace {

using namespace rapport;
using namespace rapport::test;
using namespace std::chrono_literals;
using drivers::link::CanLink;
using drivers::link::CanOptions;

constexpr std::uint32_t kBase = 0x300;

CanOptions options(std::uint32_t base = kBase) {
  CanOptions o;
  o.interface = "test0";
  o.base_id = base;
  return o;
}

hal::LinkFrame frame(std::uint64_t sequence, int people) {
  hal::LinkFrame f;
  f.sequence = sequence;
  f.capture_wall_ns = static_cast<std::int64_t>(sequence) * 66'666'667 + 1'000'000'000'000;
  f.people.count = people;
  for (int i = 0; i < people; ++i) {
    f.people.person[i].id = 300 + i;  // mod 256 on the wire
    f.people.person[i].interest = 0.2f * static_cast<float>(i);
    f.people.person[i].human_response = 0.5f;
    f.people.person[i].distance_m = 2.f + static_cast<float>(i);
    f.people.person[i].angle_deg = -10.f + 20.f * static_cast<float>(i);
  }
  return f;
}

Result<daemon::Config> parse(const std::string& toml) { return daemon::parse_config(toml, "test.toml"); }

}  // namespace

TEST(CanConfig, ParsesLinkCanAndNamesEveryBadValue) {
  auto c = parse("[link]\nkind = \"can\"\n[link.can]\ninterface = \"can1\"\nbase_id = 0x120\nbitrate = 250000\n");
  ASSERT_TRUE(c) << c.message();
  const auto& o = c.value().link.options_of<CanOptions>("can");
  EXPECT_EQ(o.interface, "can1");
  EXPECT_EQ(o.base_id, 0x120u);
  EXPECT_EQ(o.bitrate, 250000);
  auto link = daemon::make_link(c.value());
  ASSERT_TRUE(link) << link.message();
  ASSERT_NE(link.value(), nullptr);
  EXPECT_EQ(link.value()->kind(), "can");

  auto d = parse("[link]\nkind = \"can\"\n");
  ASSERT_TRUE(d) << d.message();
  const auto& def = d.value().link.options_of<CanOptions>("can");
  EXPECT_EQ(def.interface, "can0");
  EXPECT_EQ(def.base_id, 0x300u);  // the DBC's ids
  EXPECT_EQ(def.bitrate, 500000);

  // The highest base whose 32 ids are all 11-bit: 0x7E0 + 0x1F = 0x7FF.
  EXPECT_TRUE(parse("[link.can]\nbase_id = 0x7E0\n"));
  EXPECT_TRUE(parse("[link.can]\nbase_id = 0\n"));
  const auto err = [](const std::string& toml) {
    auto r = parse(toml);
    EXPECT_FALSE(r) << toml;
    return r ? std::string() : r.message();
  };
  std::string e = err("[link.can]\nbase_id = 0x800\n");
  EXPECT_NE(e.find("test.toml:2:11: [link.can] base_id: must be a multiple of 0x20"), std::string::npos) << e;
  e = err("[link.can]\nbase_id = 0x301\n");  // in range, but its ids would straddle the kernel filter's block
  EXPECT_NE(e.find("[link.can] base_id: must be a multiple of 0x20"), std::string::npos) << e;
  e = err("[link.can]\nbase_id = -32\n");
  EXPECT_NE(e.find("[link.can] base_id: must be"), std::string::npos) << e;
  e = err("[link.can]\nbitrate = 500001\n");
  EXPECT_NE(e.find("test.toml:2:11: [link.can] bitrate: must be one of 10000, 20000"), std::string::npos) << e;
  e = err("[link.can]\nbitrate = \"fast\"\n");
  EXPECT_NE(e.find("[link.can] bitrate: must be"), std::string::npos) << e;
  e = err("[link.can]\ninterface = \"can0\"\nbus = 1\n");
  EXPECT_NE(e.find("test.toml:3:7: [link.can] bus: unknown key"), std::string::npos) << e;
  e = err("[link]\nkind = \"can\"\n[link.can]\ninterface = \"\"\n");
  EXPECT_NE(e.find("[link.can] interface: required when kind = \"can\""), std::string::npos) << e;
  e = err("[link]\nkind = \"can\"\n[link.can]\ninterface = \"a-much-too-long-name\"\n");
  EXPECT_NE(e.find("[link.can] interface: \"a-much-too-long-name\" is not a network interface name"), std::string::npos)
      << e;
}

TEST(CanLayout, FourPeopleAt15HzTakeAboutTwoPercentOf500kbit) {
  // Worst-case stuffing, an 8-byte classic frame with an 11-bit id: 44 bits
  // of frame, 64 of data, 24 stuff bits, 3 of interframe space.
  EXPECT_EQ(drivers::link::can_frame_bits(8), 135);
  const double expected = (15.0 * 5 * 135 + 2.0 * 135) / 500000.0;
  EXPECT_NEAR(drivers::link::can_bus_load(500000, 4, 15.0), expected, 1e-12);
  EXPECT_LT(drivers::link::can_bus_load(500000, 4, 15.0), 0.021);
  EXPECT_LT(drivers::link::can_bus_load(125000, 4, 15.0), 0.084);
}

TEST(CanLink, PublishesOneFramePerPersonDecodedFromTheSpecWithoutAllocating) {
  CanBus bus;
  CanLink link(options(), bus.opener());
  ASSERT_TRUE(link.open());
  ASSERT_TRUE(link.service());
  // The first heartbeat at once: starting, nothing published yet.
  auto got = bus.read(50ms);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].can_id, kBase + 0x05);
  EXPECT_EQ(got[0].can_dlc, 8);
  EXPECT_EQ(got[0].data[0], 1);  // version
  EXPECT_EQ(got[0].data[1], 0);  // starting

  std::uint64_t allocations = 0;
  for (std::uint64_t s = 65534; s < 65534 + 4; ++s) {
    const hal::LinkFrame f = frame(s, static_cast<int>(s - 65534) + 1);
    realtime::AllocationScope scope;
    ASSERT_TRUE(link.publish(f));
    allocations += scope.count();
  }
  EXPECT_EQ(allocations, 0u);
  got = bus.read(50ms);
  ASSERT_EQ(got.size(), 2u + 3 + 4 + 5);  // 1 + people frames, people = 1..4
  std::size_t at = 0;
  for (std::uint64_t s = 65534; s < 65534 + 4; ++s) {
    const int people = static_cast<int>(s - 65534) + 1;
    const can_frame& start = got[at++];
    ASSERT_EQ(start.can_id, kBase + 0x00);
    ASSERT_EQ(start.can_dlc, 8);
    EXPECT_EQ(start.data[0], 1);
    EXPECT_EQ(le16(start, 1), s & 0xFFFF) << s;  // wraps at 2^16
    EXPECT_EQ(le32(start, 3), static_cast<std::uint32_t>(s * 66'666'667ULL / 1'000'000 + 1'000'000));
    EXPECT_EQ(start.data[7], people);
    for (int i = 0; i < people; ++i) {
      const can_frame& p = got[at++];
      ASSERT_EQ(p.can_id, kBase + 0x01 + static_cast<unsigned>(i));  // the slot is in the id
      ASSERT_EQ(p.can_dlc, 8);
      EXPECT_EQ(p.data[0], (300 + i) % 256);
      EXPECT_EQ(p.data[1], 50 * i);  // interest 0.2 i, x 250
      EXPECT_EQ(p.data[2], 125);     // human response 0.5
      EXPECT_EQ(p.data[3], 0);       // attention demand: no arms seen
      EXPECT_EQ(p.data[4], 0x0F);    // engagement UNKNOWN (not enough frames), head motion not analysed
      EXPECT_EQ(le16(p, 5), 2000u + 1000u * static_cast<unsigned>(i));  // mm
      EXPECT_EQ(static_cast<std::int8_t>(p.data[7]), -20 + 40 * i);     // 0.5 deg steps
    }
  }
  const auto c = link.counters();
  EXPECT_EQ(c.scores_sent, 4u);
  EXPECT_EQ(c.frames_sent, 1u + 14u);
  EXPECT_EQ(c.frames_dropped + c.scores_dropped, 0u);

  // 2 Hz: the next heartbeat half a second after the first, running.
  std::this_thread::sleep_for(520ms);
  ASSERT_TRUE(link.service());
  const auto beats = with_id(bus.read(50ms), kBase + 0x05);
  ASSERT_EQ(beats.size(), 1u);
  EXPECT_EQ(beats[0].data[1], 1);  // running
  EXPECT_EQ(le32(beats[0], 2), 65537u);
  link.close();
  const auto last = with_id(bus.read(50ms), kBase + 0x05);
  ASSERT_EQ(last.size(), 1u);
  EXPECT_EQ(last[0].data[1], 3);  // stopping
}

TEST(CanLink, AcknowledgesRequestsAndCountsMalformedFramesByKind) {
  CanBus bus;
  CanLink link(options(0x120), bus.opener());
  ASSERT_TRUE(link.open());
  bus.write(frame_of(0x130, {1, 11}));                                // PING
  bus.write(frame_of(0x131, {1, 12, 7, 0, 0}));                       // ACTIVITY_START number 7
  bus.write(frame_of(0x131, {1, 13, 0xFF, 0xFF, 2, 'h', 'i'}));       // by name
  bus.write(frame_of(0x132, {1, 14}));                                // ACTIVITY_STOP
  bus.write(frame_of(0x134, {1, 15}));                                // unknown id in the controller's range
  bus.write(frame_of(0x13F, {}));                                     // unknown too
  bus.write(frame_of(0x130, {1, 16, 0}));                             // bad DLC
  bus.write(frame_of(0x131, {1, 17, 0xFF, 0xFF, 4, 'a', 'b', 'c'}));  // a name longer than the frame
  bus.write(frame_of(0x130, {}));                                     // no version at all
  bus.write(frame_of(0x130, {2, 18}));                                // another version
  bus.write(frame_of(0x200, {1, 19}));                                // another node's traffic
  bus.write(frame_of(0x125, {1, 20}));                                // our own range, wrong way
  bus.write(frame_of(0x130 | CAN_EFF_FLAG, {1, 21}));                 // extended id
  bus.write(frame_of(0x130 | CAN_RTR_FLAG, {}));                      // remote frame
  const std::uint8_t odd[5] = {1, 2, 3, 4, 5};
  bus.write_bytes(odd, sizeof odd);  // not a can_frame record
  ASSERT_TRUE(link.service());
  // The ping is the link's to answer; the activities are the daemon's.
  hal::ActivityRequest r[3], none;
  for (auto& q : r) ASSERT_TRUE(link.next_request(q));
  EXPECT_FALSE(link.next_request(none));
  EXPECT_EQ(r[0].kind, hal::ActivityRequest::Kind::Start);
  EXPECT_EQ(r[0].number, 7);
  EXPECT_EQ(r[0].name_len, 0);
  EXPECT_EQ(r[1].number, hal::kActivityByName);
  EXPECT_EQ(std::string(r[1].name, r[1].name_len), "hi");
  EXPECT_EQ(r[2].kind, hal::ActivityRequest::Kind::Stop);
  ASSERT_TRUE(link.answer(r[0], hal::RequestResult::Done));
  ASSERT_TRUE(link.answer(r[1], hal::RequestResult::Refused));
  ASSERT_TRUE(link.answer(r[2], hal::RequestResult::Busy));
  const auto acks = with_id(bus.read(50ms), 0x126);
  ASSERT_EQ(acks.size(), 4u);
  // version, request id, tag, result (0 ok, 1 refused, 2 busy)
  const std::uint8_t want[4][4] = {{1, 0x30, 11, 0}, {1, 0x31, 12, 0}, {1, 0x31, 13, 1}, {1, 0x32, 14, 2}};
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(acks[i].can_dlc, 4);
    for (int b = 0; b < 4; ++b) EXPECT_EQ(acks[i].data[b], want[i][b]) << i << " " << b;
  }
  const auto c = link.counters();
  EXPECT_EQ(c.frames_received, 15u);
  EXPECT_EQ(c.pings, 1u);
  EXPECT_EQ(c.activity_starts, 2u);
  EXPECT_EQ(c.activity_stops, 1u);
  EXPECT_EQ(c.acks_sent, 4u);
  EXPECT_EQ(c.unknown_ids, 2u);
  EXPECT_EQ(c.bad_length, 3u);
  EXPECT_EQ(c.bad_version, 1u);
  EXPECT_EQ(c.foreign, 4u);
  EXPECT_EQ(c.bad_records, 1u);
  // The heartbeat reports the rejected input (not the foreign traffic).
  std::this_thread::sleep_for(510ms);
  ASSERT_TRUE(link.service());
  const auto beats = with_id(bus.read(50ms), 0x125);
  ASSERT_FALSE(beats.empty());
  EXPECT_EQ(beats.back().data[7], 2 + 3 + 1 + 1);
}

// MOTION at base + 0x13 (DLC 3: version, tag, moving) goes to the daemon as
// the activities do; a moving byte other than 0 or 1 is a bad value, a
// wrong DLC a bad length: neither is answered, both are counted.
TEST(CanLink, HandsMotionToTheDaemonAndCountsABadMovingByte) {
  CanBus bus;
  CanLink link(options(0x120), bus.opener());
  ASSERT_TRUE(link.open());
  (void)bus.read(20ms);                           // the heartbeat at open
  bus.write(frame_of(0x133, {1, 41, 1}));         // the robot moves
  bus.write(frame_of(0x133, {1, 42, 2}));         // neither 0 nor 1
  bus.write(frame_of(0x133, {1, 43, 0x80}));      // nor this
  bus.write(frame_of(0x133, {1, 44}));            // no moving byte
  bus.write(frame_of(0x133, {1, 45, 0, 0}));      // one byte too many
  bus.write(frame_of(0x133, {2, 46, 1}));         // another version
  bus.write(frame_of(0x133 | CAN_RTR_FLAG, {}));  // a remote frame is not a request
  bus.write(frame_of(0x133, {1, 47, 0}));         // it stopped
  ASSERT_TRUE(link.service());
  hal::ActivityRequest r[2], none;
  for (auto& q : r) ASSERT_TRUE(link.next_request(q));
  EXPECT_FALSE(link.next_request(none));
  EXPECT_EQ(r[0].kind, hal::ActivityRequest::Kind::Motion);
  EXPECT_EQ(r[0].tag, 41);
  EXPECT_TRUE(r[0].moving);
  EXPECT_EQ(r[1].kind, hal::ActivityRequest::Kind::Motion);
  EXPECT_EQ(r[1].tag, 47);
  EXPECT_FALSE(r[1].moving);
  EXPECT_TRUE(with_id(bus.read(20ms), 0x126).empty()) << "the daemon answers, not the link";
  ASSERT_TRUE(link.answer(r[0], hal::RequestResult::Done));
  ASSERT_TRUE(link.answer(r[1], hal::RequestResult::Refused));
  const auto acks = with_id(bus.read(50ms), 0x126);
  ASSERT_EQ(acks.size(), 2u);
  const std::uint8_t want[2][4] = {{1, 0x33, 41, 0}, {1, 0x33, 47, 1}};
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(acks[i].can_dlc, 4);
    for (int b = 0; b < 4; ++b) EXPECT_EQ(acks[i].data[b], want[i][b]) << i << " " << b;
  }
  hal::LinkAck last;
  ASSERT_TRUE(link.last_ack(last));
  EXPECT_EQ(last.request, hal::LinkAck::Request::Motion);
  EXPECT_EQ(last.tag, 47);
  const auto c = link.counters();
  EXPECT_EQ(c.motions, 2u);
  EXPECT_EQ(c.bad_value, 2u);
  EXPECT_EQ(c.bad_length, 2u);
  EXPECT_EQ(c.bad_version, 1u);
  EXPECT_EQ(c.foreign, 1u);
  EXPECT_EQ(c.unknown_ids, 0u);
  EXPECT_EQ(c.activity_starts + c.activity_stops + c.pings, 0u);
  // The heartbeat's rejected byte counts the bad values too.
  std::this_thread::sleep_for(510ms);
  ASSERT_TRUE(link.service());
  const auto beats = with_id(bus.read(50ms), 0x125);
  ASSERT_FALSE(beats.empty());
  EXPECT_EQ(beats.back().data[7], 2 + 2 + 1);
}

TEST(CanLink, SendsASummaryAsAHeaderAndOneFramePerPerson) {
  CanBus bus;
  CanLink link(options(0x120), bus.opener());
  ASSERT_TRUE(link.open());
  (void)bus.read(20ms);  // the heartbeat at open
  hal::ActivitySummary s;
  s.number = 513;
  s.duration_s = 30.06;
  s.people_total = 3;
  s.count = 3;
  for (int i = 0; i < 3; ++i) s.person[i] = {40 + i, 450 - 10 * i, 0.5 * (450 - 10 * i), 0.5, 0.1, 0.8, 0.2};
  ASSERT_TRUE(link.send_summary(s));
  const auto frames = bus.read(50ms);
  ASSERT_EQ(frames.size(), 4u);
  // base + 0x07: version, activity (u16), duration (u16, 0.1 s), count, total.
  EXPECT_EQ(frames[0].can_id, 0x127u);
  ASSERT_EQ(frames[0].can_dlc, 7);
  EXPECT_EQ(frames[0].data[0], 1);
  EXPECT_EQ(le16(frames[0], 1), 513u);
  EXPECT_EQ(le16(frames[0], 3), 301u);
  EXPECT_EQ(frames[0].data[5], 3);
  EXPECT_EQ(frames[0].data[6], 3);
  for (int i = 0; i < 3; ++i) {
    const can_frame& f = frames[1 + static_cast<std::size_t>(i)];
    EXPECT_EQ(f.can_id, 0x128u + static_cast<unsigned>(i));
    ASSERT_EQ(f.can_dlc, 8);
    EXPECT_EQ(f.data[0], 40 + i);
    EXPECT_EQ(le16(f, 1), static_cast<unsigned>(450 - 10 * i));
    EXPECT_EQ(le16(f, 3), 32767u);  // 0.5 in 1/65534
    EXPECT_EQ(f.data[5], 25);
    EXPECT_EQ(f.data[6], 200);
    EXPECT_EQ(f.data[7], 50);
  }
  EXPECT_EQ(link.counters().summaries_sent, 1u);
}

TEST(CanLink, CountsErrorFramesAndFailsOnBusOff) {
  CanBus bus;
  CanLink link(options(), bus.opener());
  ASSERT_TRUE(link.open());
  can_frame passive = frame_of(CAN_ERR_FLAG | CAN_ERR_CRTL, {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 0, 0});
  bus.write(passive);
  bus.write(frame_of(CAN_ERR_FLAG | CAN_ERR_PROT, {0, 0, CAN_ERR_PROT_BIT, 0, 0, 0, 0, 0}));
  ASSERT_TRUE(link.service());  // errors short of bus-off are counted, not fatal
  auto c = link.counters();
  EXPECT_EQ(c.error_frames, 2u);
  EXPECT_EQ(c.error_passive, 1u);
  EXPECT_EQ(c.bus_off, 0u);
  bus.write(frame_of(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0}));
  const Status s = link.service();
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("test0: bus-off"), std::string::npos) << s.message();
  c = link.counters();
  EXPECT_EQ(c.error_frames, 3u);
  EXPECT_EQ(c.bus_off, 1u);
  // What the link thread then does: close and open again.
  link.close();
  ASSERT_TRUE(link.open());
  EXPECT_EQ(link.counters().opens, 2u);
  ASSERT_TRUE(link.publish(frame(1, 1)));
  EXPECT_EQ(with_id(bus.read(50ms), kBase).size(), 1u);
}

TEST(CanLink, DropsAndCountsFramesTheQueueHasNoRoomForWithoutBlocking) {
  CanBus bus;
  CanLink link(options(), bus.opener());
  ASSERT_TRUE(link.open());
  bus.shrink();
  // Nobody reads: the pair fills as a congested bus's queue does.
  const auto t0 = Clock::now();
  for (std::uint64_t s = 1; s <= 400; ++s) ASSERT_TRUE(link.publish(frame(s, 4)));
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_LT(elapsed, 0.5);  // never waited for room
  const auto c = link.counters();
  EXPECT_GT(c.scores_dropped, 0u);
  EXPECT_EQ(c.scores_sent + c.scores_dropped, 400u);
  // A SCORES frame stops at its first dropped frame; a heartbeat may be dropped too.
  EXPECT_GE(c.frames_dropped, c.scores_dropped);
  EXPECT_LE(c.frames_dropped, c.scores_dropped + 1);
  const auto got = bus.read(50ms);
  EXPECT_EQ(got.size(), c.frames_sent);
}

TEST(CanLink, ReopensThroughTheLinkThreadWhenThePeerGoesAndComesBack) {
  CanBus bus;
  auto owned = std::make_unique<CanLink>(options(), bus.opener());
  CanLink* can = owned.get();
  daemon::LinkThread thread(std::move(owned), 0.1);
  thread.start();
  ASSERT_TRUE(eventually([&] { return thread.counters().state == daemon::LinkState::Up; }));
  ASSERT_TRUE(thread.offer(frame(1, 2)));
  ASSERT_TRUE(eventually([&] { return can->counters().scores_sent == 1; }));
  EXPECT_EQ(with_id(bus.read(50ms), kBase).size(), 1u);

  // The controller goes away: the link fails, and open() fails meanwhile.
  bus.set_away(true);
  bus.close_peer();
  ASSERT_TRUE(eventually([&] { return thread.counters().state == daemon::LinkState::Down; }));
  std::this_thread::sleep_for(250ms);
  EXPECT_EQ(bus.opens(), 1);
  EXPECT_GE(thread.counters().errors, 2u);  // the failure and a failed reopen at least
  const std::uint64_t beats_before = can->counters().heartbeats_sent;
  const auto back = Clock::now();
  bus.set_away(false);
  ASSERT_TRUE(eventually([&] { return thread.counters().state == daemon::LinkState::Up; }));
  EXPECT_LE(Clock::now() - back, 1s);  // every retry_s = 0.1 s
  EXPECT_EQ(bus.opens(), 2);
  // The reopened link says it is starting before any frame reaches it.
  ASSERT_TRUE(eventually([&] { return can->counters().heartbeats_sent >= beats_before + 1; }));
  ASSERT_TRUE(thread.offer(frame(2, 2)));
  ASSERT_TRUE(eventually([&] { return can->counters().scores_sent == 2; }));
  const auto got = bus.read(50ms);
  const auto beats = with_id(got, kBase + 0x05);
  ASSERT_FALSE(beats.empty());
  EXPECT_EQ(beats.front().data[1], 0);  // starting afresh on the new socket
  const auto starts = with_id(got, kBase);
  ASSERT_EQ(starts.size(), 1u);
  EXPECT_EQ(le16(starts[0], 1), 2u);
  thread.request_stop();
  thread.join();
  EXPECT_EQ(thread.counters().opens, 2u);
}

TEST(CanSocket, OpensARealCanRawSocketWhereTheKernelHasOne) {
  const int probe = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (probe < 0) GTEST_SKIP() << "no AF_CAN in this kernel (socket: " << std::generic_category().message(errno) << ")";
  ::close(probe);
  const char* env = std::getenv("RAPPORT_CAN_INTERFACE");
  const std::string name = env ? env : "vcan0";
  if (if_nametoindex(name.c_str()) == 0) GTEST_SKIP() << "AF_CAN, but no interface " << name;
  CanOptions o = options();
  o.interface = name;
  // A second socket on the interface, unfiltered, sees what the link sends
  // (the kernel loops frames back to the other sockets of an interface).
  const int listener = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  ASSERT_GE(listener, 0);
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(if_nametoindex(name.c_str()));
  ASSERT_EQ(bind(listener, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  CanLink link(o);
  ASSERT_TRUE(link.open());
  ASSERT_TRUE(link.publish(frame(7, 1)));
  EXPECT_EQ(link.counters().scores_sent, 1u);
  bool seen = false;
  for (int i = 0; i < 8 && !seen; ++i) {
    pollfd p{listener, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) break;
    can_frame f{};
    if (::recv(listener, &f, sizeof f, 0) == static_cast<ssize_t>(sizeof f))
      seen = f.can_id == kBase && f.data[7] == 1 && le16(f, 1) == 7;
  }
  EXPECT_TRUE(seen) << "no FRAME_START of sequence 7 on " << name;
  ::close(listener);
  CanOptions missing = o;
  missing.interface = "nosuchcan9";
  const auto r = drivers::link::open_socketcan(missing);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("nosuchcan9: no such interface"), std::string::npos) << r.message();
}
