// rapportd itself with [link] kind = "serial" on a pty: the synthetic world
// at its real frame rate, and the controller's side reading the line with
// the specification's decoder (controller_side.hpp). Every frame the daemon
// says it published is on the line, in order, and answered requests too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "controller_side.hpp"
#include "harness.hpp"

using namespace rapport::test;
using namespace std::chrono_literals;

namespace {

// rapportd's arguments for a run of `frames` with its serial link on
// `device` at `baud`, its configuration and status socket in `dir`; with
// `people`, on daemon_people (two people walk in at 6-9.5 s and stay), else
// on the built-in default world.
std::vector<std::string> daemon_args(const std::string& dir, const std::string& device, unsigned frames, bool people,
                                     int baud = 9600) {
  const std::string config = dir + "/rapportd.toml";
  std::ofstream(config) << "[link]\nkind = \"serial\"\n[link.serial]\ndevice = \"" << device << "\"\nbaud = " << baud
                        << "\n";
  std::vector<std::string> args = {RAPPORTD_BIN,      "--config",          config, "--frames", std::to_string(frames),
                                   "--status-socket", dir + "/status.sock"};
  if (people) {
    args.emplace_back("--scenario");
    args.emplace_back(RAPPORT_SOURCE_DIR "/tests/scenarios/daemon_people.toml");
  }
  return args;
}

}  // namespace

TEST(RapportdSerialLink, ScoresForEveryPublishedFrameInOrderAndPingsAnswered) {
  constexpr unsigned kFrames = 180;
  Pty pty;
  const std::string dir = temp_dir("link");
  Daemon d(daemon_args(dir, pty.device(), kFrames, true));
  std::vector<Msg> got;
  bool pinged = false;
  std::optional<nlohmann::json> status;  // STATUS once the ping was answered
  std::optional<nlohmann::json> late;    // STATUS after 120 frames, for the latency
  const auto until = Clock::now() + 60s;
  while (d.running() && Clock::now() < until) {
    pty.read_into(got, 50ms);
    if (!pinged && !only(got, kScores).empty()) {
      pty.write(spec_frame(kPing, {1, 42}));
      pinged = true;
    }
    // The pipeline snapshots the link's counters once per frame, so the
    // ACK may be on the line before a STATUS that counts the ping: ask
    // again until one does (the daemon runs for seconds more).
    const bool counted = status && (*status)["link"]["counters"]["pings"] == 1;
    if (pinged && !counted && !only(got, kAck).empty()) {
      StatusClient c;
      if (c.connect(dir + "/status.sock", 2s)) status = c.query("?STATUS;", "STATUS");
    }
    if (!late && only(got, kScores).size() >= 120) {
      StatusClient c;
      if (c.connect(dir + "/status.sock", 2s)) late = c.query("?STATUS;", "STATUS");
    }
  }
  pty.read_into(got, 100ms);
  const auto rc = d.wait(10s);
  ASSERT_TRUE(rc) << d.log();
  ASSERT_EQ(*rc, 0) << d.log();

  // "link serial: N frames offered, P published, D dropped, E errors"
  // (sscanf, not std::regex: GCC 12 warns inside <regex> under ASan.)
  const std::string log = d.log();
  const auto offered_at = log.find(" frames offered");
  ASSERT_NE(offered_at, std::string::npos) << log;
  const auto at = log.rfind("link serial: ", offered_at);
  ASSERT_NE(at, std::string::npos) << log;
  unsigned offered = 0, published = 0, dropped = 0;
  ASSERT_EQ(std::sscanf(log.c_str() + at, "link serial: %u frames offered, %u published, %u dropped", &offered,
                        &published, &dropped),
            3)
      << log;
  EXPECT_EQ(offered, kFrames);
  EXPECT_EQ(published + dropped, offered);
  EXPECT_LE(dropped, 1u);  // at most one frame was still queued at the stop

  const auto scores = only(got, kScores);
  // Every published frame went out: at 9600 baud none is decimated.
  EXPECT_EQ(scores.size(), published) << log;
  int with_people = 0;
  for (std::size_t i = 1; i < scores.size(); ++i)
    EXPECT_GT((le16(scores[i].payload, 1) - le16(scores[i - 1].payload, 1)) & 0xFFFF, 0u) << i;
  for (const Msg& s : scores) {
    ASSERT_GE(s.payload.size(), 8u);
    const unsigned n = s.payload[7];
    ASSERT_EQ(s.payload.size(), 8u + 8 * n);
    with_people += n > 0;
    for (unsigned k = 0; k < n; ++k) {
      const unsigned interest = s.payload[9 + 8 * k], hr = s.payload[10 + 8 * k];
      EXPECT_TRUE(interest <= 250 || interest == 255);
      EXPECT_TRUE(hr <= 250 || hr == 255);
    }
  }
  EXPECT_GT(with_people, 0) << "people are in view from about 8 s";

  // Latency, capture -> the SCORES' last byte on the controller's side, from
  // the packet's own capture time: p99 within 1.5 frame periods at 15 fps.
  std::vector<std::int64_t> latency_ms;
  latency_ms.reserve(scores.size());
  for (const Msg& s : scores)
    latency_ms.push_back(static_cast<std::int32_t>(static_cast<std::uint32_t>(s.wall_ms) - le32(s.payload, 3)));
  std::sort(latency_ms.begin(), latency_ms.end());
  ASSERT_FALSE(latency_ms.empty());
  const std::int64_t p99 = latency_ms[(latency_ms.size() * 99 + 99) / 100 - 1];
  std::printf("capture -> controller: p50 %lld ms, p99 %lld ms, max %lld ms over %zu frames\n",
              static_cast<long long>(latency_ms[latency_ms.size() / 2]), static_cast<long long>(p99),
              static_cast<long long>(latency_ms.back()), latency_ms.size());
  EXPECT_GE(latency_ms.front(), 0);
  EXPECT_LE(p99, 100);

  // STATUS showed the link while it ran, and the driver's own counters.
  ASSERT_TRUE(status) << "no STATUS while the daemon ran";
  const nlohmann::json& link = (*status)["link"];
  EXPECT_EQ(link["kind"], "serial") << link.dump();
  EXPECT_EQ(link["state"], "up") << link.dump();
  EXPECT_GT(link["published"].get<unsigned>(), 0u) << link.dump();
  EXPECT_EQ(link["reconnects"], 0) << link.dump();
  EXPECT_EQ(link["counters"]["pings"], 1) << link.dump();
  EXPECT_EQ(link["counters"]["acks_sent"], 1) << link.dump();
  EXPECT_EQ(link["last_ack"]["request"], "ping") << link.dump();
  EXPECT_EQ(link["last_ack"]["tag"], 42) << link.dump();
  EXPECT_EQ(link["last_ack"]["result"], "ok") << link.dump();
  EXPECT_GT(link["counters"]["scores_sent"].get<unsigned>(), 0u) << link.dump();
  EXPECT_EQ(link["counters"]["rx_bad_checksum"], 0) << link.dump();
  // The daemon's own measure of the same, to the device.
  ASSERT_TRUE(late) << "no STATUS after 120 frames";
  const nlohmann::json& lat = (*late)["link"]["latency_ms"];
  EXPECT_GE(lat["samples"].get<unsigned>(), 100u) << lat.dump();
  EXPECT_GT(lat["p99"].get<double>(), 0.0) << lat.dump();
  EXPECT_LE(lat["p99"].get<double>(), 100.0) << lat.dump();
  std::printf("STATUS link.latency_ms: %s\n", lat.dump().c_str());

  const auto acks = only(got, kAck);
  ASSERT_EQ(acks.size(), 1u) << log;
  EXPECT_EQ(acks[0].payload, (Bytes{1, kPing, 42, 0}));
  const auto beats = only(got, kHeartbeat);
  ASSERT_GE(beats.size(), 3u);            // 3 s at 2 Hz, plus the one at close
  EXPECT_EQ(beats.back().payload[1], 3);  // stopping
  ASSERT_FALSE(scores.empty());
  EXPECT_EQ(le32(beats.back().payload, 2) & 0xFFFF, le16(scores.back().payload, 1));
  std::filesystem::remove_all(dir);
}

// The controller starts and stops an activity over the line: its ACKs, and
// an ACTIVITY_SUMMARY whose figures are those ?ACTIVITY; gives on the
// status socket.
TEST(RapportdSerialLink, ActivityStartAndStopFromTheControllerGiveTheSummaryTheSocketShows) {
  constexpr unsigned kFrames = 240;
  Pty pty;
  const std::string dir = temp_dir("link-activity");
  Daemon d(daemon_args(dir, pty.device(), kFrames, true));
  std::vector<Msg> got;
  int with_people = 0;
  bool started = false, stopped = false;
  std::optional<nlohmann::json> activity;
  const auto until = Clock::now() + 60s;
  while (d.running() && Clock::now() < until && !activity) {
    auto more = pty.read(50ms);
    for (const Msg& m : more)
      if (m.id == kScores && m.payload.size() > 8 && m.payload[7] > 0) ++with_people;
    got.insert(got.end(), more.begin(), more.end());
    if (!started && with_people > 0) {
      pty.write(spec_frame(kStart, {1, 7, 21, 0, 0}));  // number 21, no name
      started = true;
    }
    if (started && !stopped && with_people > 30) {
      pty.write(spec_frame(kStop, {1, 8}));
      stopped = true;
    }
    if (stopped && !only(got, kSummary).empty()) {
      StatusClient c;
      if (c.connect(dir + "/status.sock", 2s)) activity = c.query("?ACTIVITY;", "ACTIVITY");
    }
  }
  ASSERT_TRUE(activity) << "no ACTIVITY_SUMMARY on the line\n" << d.log();
  (void)d.wait(30s);

  const auto acks = only(got, kAck);
  ASSERT_EQ(acks.size(), 2u) << d.log();
  EXPECT_EQ(acks[0].payload, (Bytes{1, kStart, 7, 0}));
  EXPECT_EQ(acks[1].payload, (Bytes{1, kStop, 8, 0}));
  const auto sums = only(got, kSummary);
  ASSERT_EQ(sums.size(), 1u);
  // The stop's ACK comes first, then its summary.
  EXPECT_LE(acks[1].at, sums[0].at);
  const Bytes& p = sums[0].payload;
  ASSERT_GE(p.size(), 7u);
  EXPECT_EQ(le16(p, 1), 21u);
  EXPECT_EQ(activity->value("name", ""), "activity-21");
  EXPECT_EQ(activity->value("active", true), false);
  const auto& people = (*activity)["people"];
  const unsigned count = p[5];
  ASSERT_EQ(p.size(), 7u + 8u * count);
  EXPECT_EQ(p[6], people.size());
  ASSERT_GT(count, 0u) << activity->dump();
  for (unsigned i = 0; i < count; ++i) {
    const std::size_t at = 7 + 8 * i;
    const unsigned id = p[at], samples = le16(p, at + 1);
    const nlohmann::json* match = nullptr;
    for (const auto& q : people)
      if (q["id"].get<unsigned>() % 256 == id) match = &q;
    ASSERT_NE(match, nullptr) << "person " << id << " is not in " << activity->dump();
    EXPECT_EQ(samples, (*match)["frames"].get<unsigned>());
    const double ghr = le16(p, at + 3) / 65534.0 * samples;
    EXPECT_NEAR(ghr, (*match)["ghr"].get<double>(), 5e-4 + samples * 8e-6) << i;
    EXPECT_NEAR(p[at + 5] / 250.0, (*match)["sd"].get<double>(), 0.0026) << i;
    EXPECT_NEAR(p[at + 6] / 250.0, (*match)["max"].get<double>(), 0.0026) << i;
    EXPECT_NEAR(p[at + 7] / 250.0, (*match)["min"].get<double>(), 0.0026) << i;
  }
  std::filesystem::remove_all(dir);
}

// A hostile controller: 10 000 random and mutated frames, valid PINGs among
// them. The daemon keeps running and publishing every frame, answers every
// valid PING in order, and its counters account for what it was sent.
TEST(RapportdSerialLink, TenThousandBadFramesLeaveScoresFlowingAndTheCountersRight) {
  constexpr unsigned kFrames = 225;
  constexpr int kItems = 10'000;
  Pty pty;
  const std::string dir = temp_dir("link-hostile");
  // 115200 baud: the ACKs of some 1400 PINGs take the line for a while even so.
  Daemon d(daemon_args(dir, pty.device(), kFrames, false, 115200));
  std::vector<Msg> got;
  while (d.running() && only(got, kScores).empty()) {
    pty.read_into(got, 50ms);
  }

  std::mt19937 rng(20261224);
  const auto byte = [&] { return static_cast<std::uint8_t>(rng() & 0xFF); };
  Bytes line;
  std::vector<std::uint8_t> ping_tags;
  std::vector<std::pair<std::size_t, std::size_t>> windows;  // where each 100 items end, PINGs up to there
  unsigned unknown = 0, bad_version = 0;
  for (int i = 0; i < kItems; ++i) {
    const auto tag = static_cast<std::uint8_t>(i);
    Bytes item;
    switch (rng() % 7) {
      case 0:  // a valid PING
        item = spec_frame(kPing, {1, tag});
        ping_tags.push_back(tag);
        break;
      case 1:  // garbage without a header byte
        for (unsigned n = 1 + rng() % 20; n > 0; --n) item.push_back(static_cast<std::uint8_t>(byte() % 0xFA));
        break;
      case 2:  // a wrong checksum
        item = spec_frame(kPing, {1, tag});
        item.back() ^= static_cast<std::uint8_t>(1 + rng() % 255);
        break;
      case 3:  // an impossible count
        item = {0xFA, 0xFB, static_cast<std::uint8_t>(rng() % 2 ? rng() % 3 : 201 + rng() % 55)};
        break;
      case 4:  // well framed, an id the robot does not take
        item = spec_frame(static_cast<std::uint8_t>(0x40 + rng() % 0x40), {1, tag});
        ++unknown;
        break;
      case 5:  // a PING of another version
        item = spec_frame(kPing, {static_cast<std::uint8_t>(2 + rng() % 250), tag});
        ++bad_version;
        break;
      default: {  // a PING with one bit flipped anywhere
        item = spec_frame(kPing, {1, tag});
        item[rng() % item.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
        break;
      }
    }
    line.insert(line.end(), item.begin(), item.end());
    if ((i + 1) % 100 == 0) windows.emplace_back(line.size(), ping_tags.size());
  }
  // A last valid PING after everything, so nothing is left pending.
  const Bytes last = spec_frame(kPing, {1, 0xEE});
  line.insert(line.end(), last.begin(), last.end());
  ping_tags.push_back(0xEE);
  windows.emplace_back(line.size(), ping_tags.size());

  // Sent as a controller would, a window at a time: the next 100 items once
  // the PINGs of the last are answered (or a second has passed, for a
  // PING a long bad frame holds until the next bytes), so the ACKs never
  // find the robot's transmit buffer full.
  std::size_t at = 0;
  for (const auto& [end, pings] : windows) {
    while (at < end && d.running()) {
      at += pty.write_some(line.data() + at, std::min<std::size_t>(256, end - at));
      pty.read_into(got, 1ms);
    }
    const auto give_up = Clock::now() + 1s;
    while (d.running() && only(got, kAck).size() < pings && Clock::now() < give_up) {
      pty.read_into(got, 5ms);
    }
  }
  std::optional<nlohmann::json> status;
  std::optional<Clock::time_point> answered;
  const auto until = Clock::now() + 30s;
  while (d.running() && Clock::now() < until) {
    pty.read_into(got, 50ms);
    if (!answered && only(got, kAck).size() >= ping_tags.size()) answered = Clock::now();
    // A second later: the counters in STATUS are a frame behind the line.
    if (!status && answered && Clock::now() > *answered + 1s) {
      StatusClient c;
      if (c.connect(dir + "/status.sock", 2s)) status = c.query("?STATUS;", "STATUS");
    }
  }
  const auto rc = d.wait(10s);
  ASSERT_TRUE(rc) << d.log();
  EXPECT_EQ(*rc, 0) << d.log();

  const auto acks = only(got, kAck);
  ASSERT_EQ(acks.size(), ping_tags.size()) << d.log();
  for (std::size_t i = 0; i < acks.size(); ++i) ASSERT_EQ(acks[i].payload, (Bytes{1, kPing, ping_tags[i], 0})) << i;
  // ACKs are always sent and spend the line's budget, so SCORES may be
  // decimated while they go out: every gap is counted, and the scores flow
  // on once the burst is answered.
  ASSERT_TRUE(status) << "no STATUS after the last ACK";
  const nlohmann::json& k = (*status)["link"]["counters"];
  const auto scores = only(got, kScores);
  ASSERT_GE(scores.size(), 30u);
  unsigned missing = 0;
  for (std::size_t i = 1; i < scores.size(); ++i)
    missing += ((le16(scores[i].payload, 1) - le16(scores[i - 1].payload, 1)) & 0xFFFF) - 1;
  for (std::size_t i = scores.size() - 30; i < scores.size(); ++i)
    EXPECT_EQ((le16(scores[i].payload, 1) - le16(scores[i - 1].payload, 1)) & 0xFFFF, 1u) << i;
  EXPECT_LE(missing, k["scores_decimated"].get<unsigned>() + k["scores_tx_full"].get<unsigned>()) << k.dump();
  EXPECT_EQ((*status)["link"]["reconnects"], 0) << k.dump();
  EXPECT_EQ(k["rx_bytes"].get<std::size_t>(), line.size()) << k.dump();
  EXPECT_EQ(k["pings"].get<std::size_t>(), ping_tags.size()) << k.dump();
  EXPECT_EQ(k["acks_tx_full"], 0) << k.dump();
  EXPECT_EQ(k["unknown_commands"].get<unsigned>(), unknown) << k.dump();
  EXPECT_EQ(k["rx_bad_message"].get<unsigned>(), bad_version) << k.dump();
  EXPECT_EQ(k["rx_frames"].get<std::size_t>(), ping_tags.size() + unknown) << k.dump();
  EXPECT_GT(k["rx_bad_checksum"].get<unsigned>(), 1000u) << k.dump();
  EXPECT_GT(k["rx_bad_count"].get<unsigned>(), 1000u) << k.dump();
  EXPECT_GT(k["rx_garbage_bytes"].get<unsigned>(), 10'000u) << k.dump();
  EXPECT_EQ(k["activity_starts"].get<unsigned>() + k["activity_stops"].get<unsigned>(), 0u) << k.dump();
  std::filesystem::remove_all(dir);
}

// The controller's side goes away (the USB adapter unplugged: the pty's
// master closes, its device node disappears) and comes back. With the
// default retry_s the link is back within 1 s of the device's return; the
// sequence numbers show what was lost while it was away, the daemon counted
// it, and nothing is lost after.
TEST(RapportdSerialLink, ReconnectsWithinASecondOfTheDeviceComingBackAndLosesNothingAfter) {
  constexpr unsigned kFrames = 150;
  Pty pty;
  const std::string dir = temp_dir("link-replug");
  Daemon d(daemon_args(dir, pty.device(), kFrames, false));
  std::vector<Msg> before, after;
  while (d.running() && only(before, kScores).size() < 30) {
    pty.read_into(before, 50ms);
  }
  pty.close_master();
  std::this_thread::sleep_for(1500ms);
  pty.reopen();
  const auto back = Clock::now();
  while (d.running() && only(after, kScores).size() < 30) {
    pty.read_into(after, 50ms);
  }
  std::optional<nlohmann::json> status;
  {
    StatusClient c;
    if (c.connect(dir + "/status.sock", 2s)) status = c.query("?STATUS;", "STATUS");
  }
  while (d.running()) {
    pty.read_into(after, 50ms);
  }
  const auto rc = d.wait(10s);
  ASSERT_TRUE(rc) << d.log();
  EXPECT_EQ(*rc, 0) << d.log();

  const auto s0 = only(before, kScores), s1 = only(after, kScores);
  ASSERT_GE(s1.size(), 30u) << d.log();
  EXPECT_LT(s1[0].at - back, 1s) << "the link came back after "
                                 << std::chrono::duration<double>(s1[0].at - back).count() << " s";
  const unsigned last_before = le16(s0.back().payload, 1), first_after = le16(s1[0].payload, 1);
  const unsigned lost = ((first_after - last_before) & 0xFFFF) - 1;
  std::printf("away 1.5 s: sequence %u, then %u (%u frames lost), back %.0f ms after the device\n", last_before,
              first_after, lost, std::chrono::duration<double, std::milli>(s1[0].at - back).count());
  EXPECT_GE(lost, 15u);  // 1.5 s at 15 fps, at least
  for (std::size_t i = 1; i < s1.size(); ++i)
    EXPECT_EQ((le16(s1[i].payload, 1) - le16(s1[i - 1].payload, 1)) & 0xFFFF, 1u) << i;
  ASSERT_TRUE(status);
  const nlohmann::json& link = (*status)["link"];
  EXPECT_EQ(link["reconnects"], 1) << link.dump();
  EXPECT_GE(link["dropped"].get<unsigned>(), lost) << link.dump();
  // One line for the hang-up and one for the device missing, not one per retry.
  const std::string log = d.log();
  std::size_t reports = 0;
  for (auto at = log.find("open failed"); at != std::string::npos; at = log.find("open failed", at + 1)) ++reports;
  EXPECT_LE(reports, 2u) << log;
  std::filesystem::remove_all(dir);
}
