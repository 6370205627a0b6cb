// rapport-robot itself: with --pty against rapportd on the synthetic world
// (what scripts/run-demo.sh shows), and in one-shot command mode against a
// robot played by the test on a pty, whose side is written from
// drivers/link/PROTOCOL.md (controller_side.hpp).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "controller_side.hpp"
#include "harness.hpp"

using namespace rapport::test;
using namespace std::chrono_literals;

namespace {

std::vector<nlohmann::json> json_lines(const std::string& log) {
  std::vector<nlohmann::json> out;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] == '{') out.push_back(nlohmann::json::parse(line));
  return out;
}

std::vector<nlohmann::json> of_class(const std::vector<nlohmann::json>& all, const std::string& cls) {
  std::vector<nlohmann::json> out;
  for (const auto& j : all)
    if (j["class"] == cls) out.push_back(j);
  return out;
}

bool wait_for(const std::string& path, std::chrono::milliseconds limit) {
  const auto until = Clock::now() + limit;
  while (!std::filesystem::exists(path))
    if (Clock::now() > until) return false;
    else std::this_thread::sleep_for(10ms);
  return true;
}

}  // namespace

TEST(RapportRobot, WatchesTheDaemonsScoresOnAPtyAndRunsAnActivityTypedOnStdin) {
  const std::string dir = temp_dir("robot");
  const std::string tty = dir + "/robot-tty";
  // Commands typed on stdin while it watches: a start once people are in
  // view (daemon_people: from about 8 s), a stop 2.5 s later.
  const std::string script =
      "(sleep 10; echo 'activity start greeting'; sleep 2.5; echo 'activity stop'; sleep 5) | '" +
      std::string(RAPPORT_ROBOT_BIN) + "' --pty '" + tty + "' --json --duration 15";
  Daemon robot({"/bin/sh", "-c", script});
  ASSERT_TRUE(wait_for(tty, 5s)) << robot.log();
  const std::string config = dir + "/rapportd.toml";
  std::ofstream(config) << "[detection]\nfuzzy_dir = \"" RAPPORT_SOURCE_DIR "/config/fuzzy\"\n"
                        << "[link]\nkind = \"serial\"\n[link.serial]\ndevice = \"" << tty << "\"\nbaud = 9600\n";
  const std::string scenario = RAPPORT_SOURCE_DIR "/tests/scenarios/daemon_people.toml";
  Daemon d({RAPPORTD_BIN, "--config", config, "--scenario", scenario, "--frames", "220", "--status-socket",
            dir + "/status.sock"});
  const auto rc = robot.wait(40s);
  ASSERT_TRUE(rc) << robot.log();
  EXPECT_EQ(*rc, 0) << robot.log();
  (void)d.wait(20s);

  const auto all = json_lines(robot.log());
  const auto scores = of_class(all, "SCORES");
  ASSERT_GT(scores.size(), 100u) << robot.log();
  int with_people = 0;
  for (std::size_t i = 1; i < scores.size(); ++i)
    EXPECT_EQ((scores[i]["sequence"].get<unsigned>() - scores[i - 1]["sequence"].get<unsigned>()) & 0xFFFF, 1u)
        << "at 9600 baud no frame is decimated";
  for (const auto& s : scores) with_people += !s["people"].empty();
  EXPECT_GT(with_people, 0);
  EXPECT_FALSE(of_class(all, "HEARTBEAT").empty());
  const auto acks = of_class(all, "ACK");
  ASSERT_EQ(acks.size(), 2u) << robot.log();
  EXPECT_EQ(acks[0]["request"], "ACTIVITY_START");
  EXPECT_EQ(acks[0]["result"], "ok");
  EXPECT_EQ(acks[1]["request"], "ACTIVITY_STOP");
  EXPECT_EQ(acks[1]["result"], "ok");
  const auto sums = of_class(all, "ACTIVITY_SUMMARY");
  ASSERT_EQ(sums.size(), 1u) << robot.log();
  EXPECT_TRUE(sums[0]["activity"].is_null());  // started by name
  EXPECT_NEAR(sums[0]["duration_s"].get<double>(), 2.5, 0.5);
  EXPECT_FALSE(sums[0]["people"].empty()) << sums[0].dump();
  std::filesystem::remove_all(dir);
}

TEST(RapportRobot, ACommandWaitsForItsAckAndAStopForItsSummary) {
  Pty robot;  // the test is the robot: the master; rapport-robot opens the slave
  Daemon tool({RAPPORT_ROBOT_BIN, "--serial", robot.device(), "--json", "--timeout", "5", "activity", "stop"});
  std::vector<Msg> got;
  const auto until = Clock::now() + 5s;
  while (got.empty() && Clock::now() < until) got = robot.read(50ms, 1);
  ASSERT_EQ(got.size(), 1u) << tool.log();
  EXPECT_EQ(got[0].id, kStop);
  ASSERT_EQ(got[0].payload.size(), 2u);
  const std::uint8_t tag = got[0].payload[1];
  // ACK ok, then the summary: activity 4, 3.5 s, one person of one.
  robot.write(spec_frame(kAck, {1, kStop, tag, 0}));
  robot.write(spec_frame(kSummary, {1, 4, 0, 35, 0, 1, 1, 9, 50, 0, 0xFF, 0x7F, 25, 200, 50}));
  const auto rc = tool.wait(10s);
  ASSERT_TRUE(rc);
  EXPECT_EQ(*rc, 0) << tool.log();
  const auto all = json_lines(tool.log());
  ASSERT_EQ(all.size(), 2u) << tool.log();
  EXPECT_EQ(all[0]["class"], "ACK");
  EXPECT_EQ(all[1]["class"], "ACTIVITY_SUMMARY");
  EXPECT_EQ(all[1]["activity"], 4);
  EXPECT_NEAR(all[1]["people"][0]["ghr"].get<double>(), 50 * 32767.0 / 65534.0, 1e-3);

  // Refused: exit 1. No answer: exit 2.
  Daemon refused({RAPPORT_ROBOT_BIN, "--serial", robot.device(), "activity", "start", "7"});
  got.clear();
  const auto until2 = Clock::now() + 5s;
  while (got.empty() && Clock::now() < until2) got = robot.read(50ms, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, kStart);
  robot.write(spec_frame(kAck, {1, kStart, got[0].payload[1], 1}));
  auto rc2 = refused.wait(10s);
  ASSERT_TRUE(rc2);
  EXPECT_EQ(*rc2, 1) << refused.log();
  Daemon silent({RAPPORT_ROBOT_BIN, "--serial", robot.device(), "--timeout", "0.3", "ping"});
  rc2 = silent.wait(10s);
  ASSERT_TRUE(rc2);
  EXPECT_EQ(*rc2, 2) << silent.log();
  Daemon bad({RAPPORT_ROBOT_BIN, "--serial", robot.device(), "activity", "begin"});
  rc2 = bad.wait(10s);
  ASSERT_TRUE(rc2);
  EXPECT_EQ(*rc2, 64) << bad.log();
}

// One-shot `motion start` / `motion stop`: the MOTION frame on the line as
// PROTOCOL.md lays it out, and the exit code from its ACK.
TEST(RapportRobot, MotionStartAndStopSendMotionAndWaitForTheirAck) {
  Pty robot;
  for (const bool start : {true, false}) {
    Daemon tool({RAPPORT_ROBOT_BIN, "--serial", robot.device(), "--json", "--timeout", "5", "motion",
                 start ? "start" : "stop"});
    std::vector<Msg> got;
    const auto until = Clock::now() + 5s;
    while (got.empty() && Clock::now() < until) got = robot.read(50ms, 1);
    ASSERT_EQ(got.size(), 1u) << tool.log();
    EXPECT_EQ(got[0].id, kMotion);
    ASSERT_EQ(got[0].payload.size(), 3u);
    EXPECT_EQ(got[0].payload[0], 1);
    EXPECT_EQ(got[0].payload[2], start ? 1 : 0);
    // An ACK of another request with the same tag is not its answer.
    robot.write(spec_frame(kAck, {1, kStop, got[0].payload[1], 1}));
    robot.write(spec_frame(kAck, {1, kMotion, got[0].payload[1], 0}));
    const auto rc = tool.wait(10s);
    ASSERT_TRUE(rc);
    EXPECT_EQ(*rc, 0) << tool.log();
    const auto all = json_lines(tool.log());
    ASSERT_EQ(all.size(), 1u) << tool.log();
    EXPECT_EQ(all[0]["class"], "ACK");
    EXPECT_EQ(all[0]["request"], "MOTION");
    EXPECT_EQ(all[0]["result"], "ok");
  }
}
