// rapportd itself with [link] kind = "serial" on a pty: the synthetic world
// at its real frame rate, and the controller's side reading the line with
// the specification's decoder (controller_side.hpp). Every frame the daemon
// says it published is on the line, in order, and answered requests too.
#include <gtest/gtest.h>

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "controller_side.hpp"
#include "harness.hpp"

using namespace rapport::test;
using namespace std::chrono_literals;

TEST(RapportdSerialLink, ScoresForEveryPublishedFrameInOrderAndPingsAnswered) {
  constexpr unsigned kFrames = 180;
  Pty pty;
  const std::string dir = temp_dir("link");
  const std::string config = dir + "/rapportd.toml";
  std::ofstream(config) << "[detection]\nfuzzy_dir = \"" RAPPORT_SOURCE_DIR "/config/fuzzy\"\n"
                        << "[link]\nkind = \"serial\"\n[link.serial]\ndevice = \"" << pty.device()
                        << "\"\nbaud = 9600\n";
  // daemon_people: two people walk in at 6-9.5 s and stay.
  const std::string scenario = RAPPORT_SOURCE_DIR "/tests/scenarios/daemon_people.toml";
  Daemon d({RAPPORTD_BIN, "--config", config, "--scenario", scenario, "--frames", std::to_string(kFrames),
            "--status-socket", dir + "/status.sock"});
  std::vector<Msg> got;
  bool pinged = false;
  std::optional<nlohmann::json> status;  // STATUS once the ping was answered
  const auto until = Clock::now() + 60s;
  while (d.running() && Clock::now() < until) {
    auto more = pty.read(50ms);
    got.insert(got.end(), more.begin(), more.end());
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
  }
  auto rest = pty.read(100ms);
  got.insert(got.end(), rest.begin(), rest.end());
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

  // STATUS showed the link while it ran, and the driver's own counters.
  ASSERT_TRUE(status) << "no STATUS while the daemon ran";
  const nlohmann::json& link = (*status)["link"];
  EXPECT_EQ(link["kind"], "serial") << link.dump();
  EXPECT_EQ(link["state"], "up") << link.dump();
  EXPECT_GT(link["published"].get<unsigned>(), 0u) << link.dump();
  EXPECT_EQ(link["reconnects"], 0) << link.dump();
  EXPECT_EQ(link["counters"]["pings"], 1) << link.dump();
  EXPECT_EQ(link["counters"]["acks_sent"], 1) << link.dump();
  EXPECT_GT(link["counters"]["scores_sent"].get<unsigned>(), 0u) << link.dump();
  EXPECT_EQ(link["counters"]["rx_bad_checksum"], 0) << link.dump();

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
  const std::string config = dir + "/rapportd.toml";
  std::ofstream(config) << "[detection]\nfuzzy_dir = \"" RAPPORT_SOURCE_DIR "/config/fuzzy\"\n"
                        << "[link]\nkind = \"serial\"\n[link.serial]\ndevice = \"" << pty.device()
                        << "\"\nbaud = 9600\n";
  const std::string scenario = RAPPORT_SOURCE_DIR "/tests/scenarios/daemon_people.toml";
  Daemon d({RAPPORTD_BIN, "--config", config, "--scenario", scenario, "--frames", std::to_string(kFrames),
            "--status-socket", dir + "/status.sock"});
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
