// rapportd with its serial link on a pty: the controller says MOTION, as an
// operator's ?MOTION would, and the pipeline takes it from the line alone.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "controller_side.hpp"
#include "harness.hpp"

using namespace rapport::test;
using namespace std::chrono_literals;

// MOTION start: the ACK, ?MOTION; says moving, and DETECTIONS the near
// field from the next frame; MOTION stop: the background is relearnt and
// takes over again. A MOTION whose moving byte is neither 0 nor 1 changes
// nothing and is not answered. Each change is logged as the link's.
TEST(RapportdSerialLink, MotionFromTheControllerSwitchesTheForegroundAndRelearns) {
  Pty pty;
  const std::string dir = temp_dir("link-motion");
  const std::string config = dir + "/rapportd.toml", sock = dir + "/status.sock";
  std::ofstream(config) << "[link]\nkind = \"serial\"\n[link.serial]\ndevice = \"" << pty.device()
                        << "\"\nbaud = 9600\n";
  // NOLINTNEXTLINE(bugprone-suspicious-missing-comma): the path is one literal, joined
  Daemon d({RAPPORTD_BIN, "--config", config, "--scenario", RAPPORT_SOURCE_DIR "/tests/scenarios/daemon_people.toml",
            "--frames", "900", "--status-socket", sock});
  StatusClient c;
  ASSERT_TRUE(c.connect(sock, 10s)) << d.log();
  std::vector<Msg> got;  // the line is read throughout, so the link never finds it full
  // Waits until DETECTIONS shows `foreground`; returns the last reply.
  const auto wait_for = [&](const std::string& foreground, std::chrono::seconds within) {
    nlohmann::json det;
    const auto end = Clock::now() + within;
    while (Clock::now() < end && d.running()) {
      pty.read_into(got, 20ms);
      auto j = c.query("?DETECTIONS;", "DETECTIONS");
      if (!j) break;
      det = *j;
      if (det["foreground"] == foreground) break;
    }
    return det;
  };
  const auto ack_of = [&](std::uint8_t tag) -> std::optional<Msg> {
    const auto end = Clock::now() + 5s;
    while (Clock::now() < end && d.running()) {
      for (const Msg& m : only(got, kAck))
        if (m.payload.size() == 4 && m.payload[2] == tag) return m;
      pty.read_into(got, 20ms);
    }
    return std::nullopt;
  };

  ASSERT_EQ(wait_for("background", 60s)["foreground"], "background") << d.log();
  pty.write(spec_frame(kMotion, {1, 6, 2}));  // malformed: neither moves nor stopped
  pty.write(spec_frame(kMotion, {1, 7, 1}));
  auto ack = ack_of(7);
  ASSERT_TRUE(ack) << "no ACK of MOTION start\n" << d.log();
  EXPECT_EQ(ack->payload, (Bytes{1, kMotion, 7, 0}));
  auto m = c.query("?MOTION;", "MOTION");
  ASSERT_TRUE(m) << d.log();
  EXPECT_EQ((*m)["moving"], true) << m->dump();
  auto det = wait_for("near_field", 20s);
  EXPECT_EQ(det["foreground"], "near_field") << det.dump();
  EXPECT_EQ(det["moving"], true) << det.dump();
  EXPECT_EQ(det["background_ready"], false) << det.dump();

  pty.write(spec_frame(kMotion, {1, 8, 0}));
  ack = ack_of(8);
  ASSERT_TRUE(ack) << "no ACK of MOTION stop\n" << d.log();
  EXPECT_EQ(ack->payload, (Bytes{1, kMotion, 8, 0}));
  m = c.query("?MOTION;", "MOTION");
  ASSERT_TRUE(m) << d.log();
  EXPECT_EQ((*m)["moving"], false) << m->dump();
  // learn_frames (2 s of frames) later, the relearnt model.
  det = wait_for("background", 60s);
  EXPECT_EQ(det["foreground"], "background") << det.dump();
  EXPECT_EQ(det["moving"], false) << det.dump();
  const auto st = c.query("?STATUS;", "STATUS");
  ASSERT_TRUE(st) << d.log();
  EXPECT_EQ((*st)["detection"]["foreground"], "background") << st->dump();
  EXPECT_EQ((*st)["detection"]["moving"], false) << st->dump();
  const nlohmann::json& link = (*st)["link"];
  EXPECT_EQ(link["last_ack"]["request"], "motion") << link.dump();
  EXPECT_EQ(link["last_ack"]["tag"], 8) << link.dump();
  EXPECT_EQ(link["last_ack"]["result"], "ok") << link.dump();
  EXPECT_EQ(link["counters"]["motions"], 2) << link.dump();
  EXPECT_EQ(link["counters"]["rx_bad_message"], 1) << link.dump();
  EXPECT_EQ(link["activity"]["requests"], 2) << link.dump();

  d.signal(SIGTERM);
  while (d.running()) pty.read_into(got, 50ms);
  const auto rc = d.wait(30s);
  ASSERT_TRUE(rc) << d.log();
  EXPECT_EQ(*rc, 0) << d.log();
  const auto acks = only(got, kAck);
  ASSERT_EQ(acks.size(), 2u) << "the malformed MOTION is not answered";
  const std::string log = d.log();
  EXPECT_NE(log.find("motion: the robot moves (robot link): detection on the near field"), std::string::npos) << log;
  EXPECT_NE(log.find("motion: the robot stopped (robot link): relearning the background"), std::string::npos) << log;
  EXPECT_EQ(log.find("(status socket)"), std::string::npos) << log;
  std::filesystem::remove_all(dir);
}
