// End-to-end tests of the rapportd binary through its real interfaces.
#include <signal.h>
#include <sysexits.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "harness.hpp"

using namespace rapport::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

// RAPPORTD_BIN in the environment tests another build, e.g. the installed one.
const char* const RAPPORTD = std::getenv("RAPPORTD_BIN") ? std::getenv("RAPPORTD_BIN") : RAPPORTD_BIN;
const char* const CONFIG = std::getenv("RAPPORTD_CONFIG") ? std::getenv("RAPPORTD_CONFIG")
                                                          : RAPPORT_SOURCE_DIR "/config/rapportd.toml";

// Written configs name the source tree's rule bases (a file without
// fuzzy_dir would use the compiled-in copies, which are the same files).
const std::string kRules = "[detection]\nfuzzy_dir = \"" RAPPORT_SOURCE_DIR "/config/fuzzy\"\n";

std::vector<std::string> rapportd(std::vector<std::string> extra) {
  std::vector<std::string> args = {RAPPORTD, "--config", CONFIG};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

}  // namespace

// The issue's acceptance run: 300 frames of the default scenario at the real
// frame rate; STATUS during the run shows frames, no misses, no allocations.
TEST(Rapportd, RunsThreeHundredFramesWithoutMissesOrAllocations) {
  const std::string dir = temp_dir("run300");
  const std::string sock = dir + "/status.sock";
  Daemon d(rapportd({"--frames", "300", "--status-socket", sock}));
  StatusClient c;
  ASSERT_TRUE(c.connect(sock, 10s)) << d.log();
  auto version = c.next(2s);
  ASSERT_TRUE(version) << d.log();
  EXPECT_EQ((*version)["class"], "VERSION");

  // Sample STATUS late in the run, when the steady-state count is meaningful.
  nlohmann::json status;
  const auto end = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < end) {
    auto s = c.query("?STATUS;", "STATUS");
    if (!s) break;
    status = *s;
    if (status["frames"]["processed"].get<int>() >= 200) break;
    std::this_thread::sleep_for(200ms);
  }
  ASSERT_FALSE(status.is_null()) << d.log();
  EXPECT_GE(status["frames"]["processed"].get<int>(), 200) << status.dump();
#ifndef RAPPORT_SANITIZER  // sanitizers slow every thread down several times
  EXPECT_EQ(status["deadline_misses"].get<int>(), 0) << status.dump();
  EXPECT_NEAR(status["fps"].get<double>(), 15.0, 1.5) << status.dump();
#endif
  EXPECT_EQ(status["allocations_per_frame"].get<double>(), 0.0) << status.dump();
  EXPECT_EQ(status["camera_allocations_per_frame"].get<double>(), 0.0) << status.dump();
  EXPECT_EQ(status["source"]["kind"], "synthetic");
  EXPECT_EQ(status["source"]["state"], "running");
  EXPECT_GT(status["frame_ms"]["max"].get<double>(), 0.0);
  const auto& frames = status["frames"];
  EXPECT_GE(frames["captured"].get<int>(),
            frames["processed"].get<int>() + frames["dropped"].get<int>() + frames["skipped"].get<int>() - 1);

  auto rc = d.wait(60s);
  ASSERT_TRUE(rc) << d.log();
  EXPECT_EQ(*rc, 0) << d.log();
  EXPECT_FALSE(fs::exists(sock)) << "the socket file is removed on exit";
  fs::remove_all(dir);
}

TEST(Rapportd, BadConfigExitsWithExConfigNamingFileAndKey) {
  const std::string dir = temp_dir("badcfg");
  const std::string cfg = dir + "/bad.toml";
  std::ofstream(cfg) << "[pipeline]\nring_buffers = \"four\"\n";
  auto [rc, out] = run_command({RAPPORTD, "--config", cfg, "--status-socket", dir + "/s.sock"});
  EXPECT_EQ(rc, EX_CONFIG) << out;
  EXPECT_NE(out.find(cfg + ":2:"), std::string::npos) << out;
  EXPECT_NE(out.find("ring_buffers: must be an integer"), std::string::npos) << out;
  EXPECT_NE(out.find("<3>"), std::string::npos) << "logged at error priority: " << out;
  EXPECT_FALSE(fs::exists(dir + "/s.sock")) << "nothing started";

  auto [rc2, out2] = run_command({RAPPORTD, "--config", dir + "/missing.toml"});
  EXPECT_EQ(rc2, EX_CONFIG) << out2;
  EXPECT_NE(out2.find("missing.toml: cannot open"), std::string::npos) << out2;

  auto [rc3, out3] = run_command({RAPPORTD, "--scenario", dir + "/nope.toml", "--check-config"});
  EXPECT_EQ(rc3, EX_CONFIG) << out3;

  // A directory where a file belongs is not an empty file (issue 18, defect 9).
  auto [rc4, out4] = run_command({RAPPORTD, "--config", dir, "--check-config"});
  EXPECT_EQ(rc4, EX_CONFIG) << out4;
  EXPECT_NE(out4.find(dir + ": is a directory"), std::string::npos) << out4;
  auto [rc5, out5] = run_command({RAPPORTD, "--scenario", dir, "--check-config"});
  EXPECT_EQ(rc5, EX_CONFIG) << out5;
  EXPECT_NE(out5.find(dir + ": is a directory"), std::string::npos) << out5;
  fs::remove_all(dir);
}

// Detection runs in the pipeline: ?DETECTIONS; shows the verdicts, STATUS
// the summary, and the debug log one line per frame with faces. The default
// scenario's person walks up to 1.5 m facing the camera within 10 s.
namespace {

// The people the detections started: tracked, shown on ?PEOPLE; with every
// field, and keeping their ids from one query to the next.
void expect_tracked_people(StatusClient& c, Daemon& d) {
  nlohmann::json first, later, status;
  const auto end = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < end && later.is_null()) {
    auto p = c.query("?PEOPLE;", "PEOPLE");
    if (!p) break;
    if (!(*p)["people"].empty()) {
      if (first.is_null()) {
        first = *p;
      } else if ((*p)["sequence"].get<std::uint64_t>() >= first["sequence"].get<std::uint64_t>() + 5) {
        later = *p;
        if (auto s = c.query("?STATUS;", "STATUS")) status = *s;
      }
    }
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_FALSE(later.is_null()) << "nobody tracked\n" << first.dump() << "\n" << d.log();
  const nlohmann::json& p = first["people"][0];
  for (const char* k : {"id", "head_px", "face_rect", "position_m", "distance_m", "angle_deg", "confidence",
                        "occluded_fraction", "age_frames", "interest", "human_response"})
    EXPECT_TRUE(p.contains(k)) << k << " " << p.dump();
  EXPECT_GT(p["id"].get<int>(), 0);
  ASSERT_EQ(p["position_m"].size(), 3u);
  ASSERT_EQ(p["face_rect"].size(), 4u);
  const double x = p["position_m"][0], y = p["position_m"][1], z = p["position_m"][2];
  EXPECT_GT(z, 0.4) << p.dump();
  EXPECT_NEAR(p["distance_m"].get<double>(), std::sqrt(x * x + y * y + z * z), 0.01) << p.dump();
  EXPECT_NEAR(p["angle_deg"].get<double>(), std::atan2(x, z) * 180.0 / M_PI, 0.1) << p.dump();
  EXPECT_GE(p["confidence"].get<double>(), 0.0);
  EXPECT_LE(p["confidence"].get<double>(), 1.0);
  EXPECT_GE(p["occluded_fraction"].get<double>(), 0.0);
  EXPECT_LE(p["occluded_fraction"].get<double>(), 1.0);
  bool kept = false;
  for (const auto& q : later["people"])
    kept = kept || (q["id"] == p["id"] && q["age_frames"].get<int>() > p["age_frames"].get<int>());
  EXPECT_TRUE(kept) << "id " << p["id"] << " not kept:\n" << first.dump() << "\n" << later.dump();
  ASSERT_FALSE(status.is_null());
  EXPECT_TRUE(status["tracking"]["enabled"].get<bool>()) << status.dump();
  EXPECT_GE(status["tracking"]["started"].get<int>(), 1) << status.dump();
  EXPECT_GE(status["people"].get<int>(), 1) << status.dump();
}

}  // namespace

// One daemon run (the sanitizer builds are slow): detections, then the
// people they started.
TEST(Rapportd, DetectionsOnTheStatusSocketAndInTheDebugLog) {
  const std::string dir = temp_dir("detect");
  const std::string sock = dir + "/status.sock";
  // In real time: a sanitizer build then skips frames rather than running
  // the scenario ahead of the background model.
  // NOLINTNEXTLINE(bugprone-suspicious-missing-comma): the path is one literal, joined
  Daemon d(rapportd({"--scenario", RAPPORT_SOURCE_DIR "/tests/scenarios/daemon_people.toml", "--frames", "300",
                     "--status-socket", sock, "--log-level", "debug"}));
  StatusClient c;
  ASSERT_TRUE(c.connect(sock, 10s)) << d.log();
  nlohmann::json det, status;
  std::uint64_t accepted = 0;
  const auto end = std::chrono::steady_clock::now() + 90s;
  while (std::chrono::steady_clock::now() < end) {
    auto j = c.query("?DETECTIONS;", "DETECTIONS");
    auto s = c.query("?STATUS;", "STATUS");
    if (!j || !s) break;
    det = *j;
    status = *s;
    accepted = det["totals"]["accepted"].get<std::uint64_t>();
    if (accepted > 0 && det["background_ready"].get<bool>()) break;
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_FALSE(det.is_null()) << d.log();
  EXPECT_TRUE(det["enabled"].get<bool>()) << det.dump();
  EXPECT_TRUE(det["background_ready"].get<bool>()) << det.dump();
  EXPECT_GT(accepted, 0u) << det.dump() << "\n" << d.log();
  EXPECT_GT(det["stereo_density"].get<double>(), 0.3) << det.dump();
  EXPECT_EQ(status["detection"]["totals"]["frames"].get<std::uint64_t>() > 0, true) << status.dump();
  expect_tracked_people(c, d);
  auto rc = d.wait(120s);
  ASSERT_TRUE(rc) << d.log();
  EXPECT_EQ(*rc, 0) << d.log();
  EXPECT_NE(d.log().find("<7>detection: frame "), std::string::npos) << d.log();
  EXPECT_NE(d.log().find(" accepted (VisiblePerson "), std::string::npos) << d.log();
  fs::remove_all(dir);
}

TEST(Rapportd, MissingRuleBasesAreAConfigError) {
  const std::string dir = temp_dir("nofcl");
  const std::string cfg = dir + "/r.toml";
  std::ofstream(cfg) << "[detection]\nfuzzy_dir = \"nowhere\"\n";
  auto [rc, out] = run_command({RAPPORTD, "--config", cfg, "--check-config"});
  EXPECT_EQ(rc, EX_CONFIG) << out;
  EXPECT_NE(out.find("[detection] fuzzy_dir"), std::string::npos) << out;
  EXPECT_NE(out.find(dir + "/nowhere/FST1.fcl"), std::string::npos) << out;
  // Without detection the same file is fine.
  std::ofstream(cfg) << "[detection]\nenabled = false\nfuzzy_dir = \"nowhere\"\n";
  auto [rc2, out2] = run_command({RAPPORTD, "--config", cfg, "--check-config"});
  EXPECT_EQ(rc2, 0) << out2;
  fs::remove_all(dir);
}

TEST(Rapportd, CheckConfigValidatesAndExits) {
  auto [rc, out] = run_command(rapportd({"--check-config"}));
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("configuration OK (source synthetic, link none)"), std::string::npos) << out;
  // --source NAME[:ARG] goes through the source table.
  auto [rc2, out2] = run_command(rapportd({"--source", "webcam:0", "--check-config"}));
  EXPECT_EQ(rc2, EX_CONFIG) << out2;
  EXPECT_NE(out2.find("unknown source 'webcam' (known: synthetic, replay"), std::string::npos) << out2;
  auto [rc3, out3] = run_command(rapportd({"--source", "replay", "--check-config"}));
  EXPECT_EQ(rc3, EX_CONFIG) << out3;
  EXPECT_NE(out3.find("needs a directory"), std::string::npos) << out3;
  // The recording is opened as start-up would (issue 18, defect 8).
  auto [rc4, out4] = run_command(rapportd({"--source", "replay:/nowhere", "--fast", "--check-config"}));
  EXPECT_EQ(rc4, EX_CONFIG) << out4;
  EXPECT_NE(out4.find("[source.replay] dir: recording directory '/nowhere' does not exist"), std::string::npos) << out4;
  // It names every file start-up would read.
  EXPECT_NE(out.find("reads " + std::string(CONFIG)), std::string::npos) << out;
  EXPECT_NE(out.find("/fuzzy/FSTI.fcl"), std::string::npos) << out;
  EXPECT_NE(out.find("haarcascade_frontalface_default.xml"), std::string::npos) << out;
}

// A new user's first run: no configuration anywhere, from a build tree. The
// built-in defaults carry their own rule bases and scenario.
TEST(Rapportd, BuiltInDefaultsRunWithoutAnyFile) {
  if (fs::exists("/etc/rapportd/rapportd.toml")) GTEST_SKIP() << "an installed configuration would be read";
  auto [rc, out] = run_command({RAPPORTD, "--check-config"});
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("reads <built-in>/FST1.fcl"), std::string::npos) << out;
  EXPECT_NE(out.find("reads <built-in>/default.toml"), std::string::npos) << out;
  const std::string dir = temp_dir("builtin");
  auto [rc2, out2] = run_command({RAPPORTD, "--frames", "40", "--fast", "--status-socket", dir + "/s.sock"});
  EXPECT_EQ(rc2, 0) << out2;
  EXPECT_NE(out2.find("stopped after 40 frames"), std::string::npos) << out2;
  fs::remove_all(dir);
}

// systemd's side of the protocol, played through a real NOTIFY_SOCKET.
TEST(Rapportd, NotifiesReadyPingsWatchdogAndStopsOnSigterm) {
  const std::string dir = temp_dir("notify");
  NotifyListener notify(dir + "/notify.sock");
  Daemon d(rapportd({"--status-socket", dir + "/s.sock"}),
           {{"NOTIFY_SOCKET", notify.path()}, {"WATCHDOG_USEC", "400000"}}, true);
  ASSERT_TRUE(notify.wait_for("READY=1", 10s)) << d.log();
  int pings = 0;
  const auto end = std::chrono::steady_clock::now() + 1500ms;
  while (std::chrono::steady_clock::now() < end)
    if (auto m = notify.next(500ms); m && m->find("WATCHDOG=1") != std::string::npos) ++pings;
  EXPECT_GE(pings, 5) << "pings at half of WATCHDOG_USEC (200 ms) over 1.5 s";

  const auto t0 = std::chrono::steady_clock::now();
  d.signal(SIGTERM);
  EXPECT_TRUE(notify.wait_for("STOPPING=1", 1s));
  auto rc = d.wait(1s);
  ASSERT_TRUE(rc) << "exit within 1 s of SIGTERM\n" << d.log();
  EXPECT_EQ(*rc, 0) << d.log();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  fs::remove_all(dir);
}

TEST(Rapportd, StalledPipelineStopsWatchdogPings) {
  const std::string dir = temp_dir("stall");
  NotifyListener notify(dir + "/notify.sock");
  const int wd_ms = 400;
  Daemon d(rapportd({"--status-socket", dir + "/s.sock", "--fault", "stall-pipeline-after=20"}),
           {{"NOTIFY_SOCKET", notify.path()}, {"WATCHDOG_USEC", std::to_string(wd_ms * 1000)}}, true);
  ASSERT_TRUE(notify.wait_for("READY=1", 10s)) << d.log();
  // Wait until the pipeline has stalled at frame 20, as STATUS shows it.
  StatusClient c;
  ASSERT_TRUE(c.connect(dir + "/s.sock", 5s));
  int processed = 0;
  for (int i = 0; i < 100 && processed < 20; ++i) {
    std::this_thread::sleep_for(100ms);
    auto s = c.query("?STATUS;", "STATUS");
    ASSERT_TRUE(s) << d.log();
    processed = (*s)["frames"]["processed"].get<int>();
  }
  ASSERT_EQ(processed, 20) << d.log();
  // The pings must stop: at most one more (already under way) within a
  // watchdog period of the stall, then silence for several periods. Receive
  // continuously so every ping is stamped when it arrives.
  using Clock = std::chrono::steady_clock;
  const auto stalled_by = Clock::now();
  const auto period = std::chrono::milliseconds(wd_ms);
  Clock::time_point last_ping{};
  std::string timeline;
  bool quiet = false;
  while (Clock::now() - stalled_by < 10s) {
    if (auto m = notify.next(20ms); m && m->find("WATCHDOG=1") != std::string::npos) {
      last_ping = Clock::now();
      timeline += std::to_string((last_ping - stalled_by) / 1ms) + " ms, ";
    }
    const auto silent_since = std::max(last_ping, stalled_by);
    if (Clock::now() - silent_since >= 3 * period) {
      quiet = true;
      break;
    }
  }
  ASSERT_TRUE(quiet) << "pings after the stall at: " << timeline;
#ifndef RAPPORT_SANITIZER  // sanitizer builds on a loaded machine may schedule late
  EXPECT_LE(std::max(last_ping, stalled_by) - stalled_by, period) << "pings after the stall at: " << timeline;
#endif
  EXPECT_TRUE(d.running()) << "the stalled daemon stays alive for systemd to act";
  // STATUS says so (issue 18, defect 5: it showed 14.99 fps for 6 s): the
  // rate falls to 0 within its 2 s window, the last frame ages, and the
  // camera, still delivering, is not blamed.
  std::optional<nlohmann::json> st;
  while (Clock::now() - stalled_by < 4s) {
    st = c.query("?STATUS;", "STATUS");
    ASSERT_TRUE(st) << d.log();
    if ((*st)["fps"].get<double>() == 0.0) break;
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ((*st)["fps"].get<double>(), 0.0) << st->dump();
  EXPECT_LE(Clock::now() - stalled_by, 3s) << "fps reached 0 late";
  EXPECT_GE((*st)["last_frame_age_s"].get<double>(), 1.5) << st->dump();
  EXPECT_EQ((*st)["frames"]["processed"], 20);
  EXPECT_EQ((*st)["source"]["state"], "running") << st->dump();
  EXPECT_LT((*st)["source"]["last_capture_age_s"].get<double>(), 0.5) << st->dump();
  // It still stops cleanly on SIGTERM.
  d.signal(SIGTERM);
  auto rc = d.wait(2s);
  ASSERT_TRUE(rc) << d.log();
  EXPECT_EQ(*rc, 0);
  fs::remove_all(dir);
}

TEST(Rapportd, SighupReloadsTheLogLevel) {
  const std::string dir = temp_dir("hup");
  const std::string cfg = dir + "/r.toml";
  std::ofstream(cfg) << kRules << "[log]\nlevel = \"info\"\n";
  NotifyListener notify(dir + "/notify.sock");
  Daemon d({RAPPORTD, "--config", cfg, "--status-socket", dir + "/s.sock"}, {{"NOTIFY_SOCKET", notify.path()}});
  ASSERT_TRUE(notify.wait_for("READY=1", 10s)) << d.log();
  std::ofstream(cfg) << kRules << "[log]\nlevel = \"debug\"\n";
  d.signal(SIGHUP);
  EXPECT_TRUE(notify.wait_for("RELOADING=1", 2s));
  EXPECT_TRUE(notify.wait_for("READY=1", 2s));
  d.signal(SIGTERM);
  ASSERT_TRUE(d.wait(2s));
  EXPECT_NE(d.log().find("log level debug"), std::string::npos) << d.log();
  fs::remove_all(dir);
}

// --record writes the documented format; replaying it works; removing the
// recording mid-run fails the source for good and ends the run.
TEST(Rapportd, RecordsReplaysAndEndsOnAFailedRecording) {
  const std::string dir = temp_dir("rec");
  const std::string rec = dir + "/rec";
  {
    auto [rc, out] = run_command(rapportd({"--frames", "40", "--record", rec, "--status-socket", dir + "/a.sock"}));
    ASSERT_EQ(rc, 0) << out;
  }
  ASSERT_TRUE(fs::exists(rec + "/calibration.yml"));
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(rec + "/right")) pngs += e.path().extension() == ".png";
  EXPECT_GE(pngs, 40) << "every captured frame recorded";

  const std::string sock = dir + "/b.sock";
  const std::string cfg = dir + "/replay.toml";
  std::ofstream(cfg) << kRules << "[source]\nkind = \"replay\"\nretry_s = 0.2\n[source.replay]\ndir = \"" << rec
                     << "\"\nloop = true\n";
  Daemon d({RAPPORTD, "--config", cfg, "--status-socket", sock});
  StatusClient c;
  ASSERT_TRUE(c.connect(sock, 10s)) << d.log();
  // Replay at the recorded 15 fps; sanitizer builds may be slower, so poll.
  std::optional<nlohmann::json> s;
  for (int i = 0; i < 100; ++i) {
    std::this_thread::sleep_for(100ms);
    s = c.query("?STATUS;", "STATUS");
    ASSERT_TRUE(s) << d.log();
    if ((*s)["frames"]["processed"].get<int>() > 5) break;
  }
  EXPECT_EQ((*s)["source"]["kind"], "replay");
  EXPECT_GT((*s)["frames"]["processed"].get<int>(), 5) << s->dump();

  // A recording does not heal: its failure is final (no retry, no rewind
  // to frame 0 even with loop = true), and the run ends with EX_DATAERR.
  fs::remove_all(rec);
  auto rc = d.wait(10s);
  ASSERT_TRUE(rc) << "a replay that failed for good ends the run\n" << d.log();
  EXPECT_EQ(*rc, EX_DATAERR) << d.log();
  EXPECT_NE(d.log().find("<3>source replay failed: replay: "), std::string::npos) << d.log();
  EXPECT_NE(d.log().find(rec + "/"), std::string::npos) << "the error names the file\n" << d.log();
  EXPECT_EQ(d.log().find("recovered"), std::string::npos) << d.log();
  fs::remove_all(dir);
}

// --wait-for-client (the golden test's mode): no frame before the client's
// first snapshot request, every frame to a client that sent ?WATCH first,
// and the final state served until the client leaves.
TEST(Rapportd, WaitForClientHoldsTheFirstFrameAndServesAfterTheLast) {
  const std::string dir = temp_dir("waitclient");
  const std::string sock = dir + "/s.sock";
  Daemon d(rapportd({"--fast", "--frames", "20", "--status-socket", sock, "--wait-for-client"}));
  {
    StatusClient c;
    ASSERT_TRUE(c.connect(sock, 10s)) << d.log();
    ASSERT_TRUE(c.next(5s)) << d.log();  // VERSION
    std::this_thread::sleep_for(500ms);
    EXPECT_EQ(d.log().find("first frame processed"), std::string::npos) << d.log();
    ASSERT_TRUE(c.send("?WATCH={\"enable\":true};?STATUS;"));
    std::vector<std::uint64_t> seqs;
    const auto end = std::chrono::steady_clock::now() + 120s;
    while (seqs.size() < 20 && std::chrono::steady_clock::now() < end) {
      auto j = c.next(1s);
      if (j && (*j)["class"] == "FRAME") seqs.push_back((*j)["sequence"].get<std::uint64_t>());
    }
    ASSERT_EQ(seqs.size(), 20u) << d.log();
    for (std::size_t i = 1; i < seqs.size(); ++i) EXPECT_EQ(seqs[i], seqs[0] + i);
    std::this_thread::sleep_for(500ms);  // past the last frame: still serving
    auto s = c.query("?STATUS;", "STATUS");
    ASSERT_TRUE(s) << d.log();
    EXPECT_EQ((*s)["frames"]["processed"], 20);
    EXPECT_EQ((*s)["sequence"], seqs.back());
  }
  auto rc = d.wait(10s);  // the client has gone
  ASSERT_TRUE(rc) << d.log();
  EXPECT_EQ(*rc, 0) << d.log();

  Daemon waiting(rapportd({"--fast", "--status-socket", dir + "/t.sock", "--wait-for-client"}));
  {
    StatusClient c;  // connected, but asks for nothing
    ASSERT_TRUE(c.connect(dir + "/t.sock", 10s)) << waiting.log();
    waiting.signal(SIGTERM);
    rc = waiting.wait(5s);
  }
  ASSERT_TRUE(rc) << waiting.log();
  EXPECT_EQ(*rc, 0);
  EXPECT_EQ(waiting.log().find("first frame processed"), std::string::npos) << waiting.log();
  fs::remove_all(dir);
}

// ?MOTION through the daemon: the pipeline takes it at the next frame
// (DETECTIONS.foreground becomes near_field), and after the stop the
// background is relearnt and takes over again; each change is logged.
TEST(Rapportd, MotionFromTheStatusSocketSwitchesTheForegroundAndRelearns) {
  const std::string dir = temp_dir("motion");
  const std::string sock = dir + "/status.sock";
  // NOLINTNEXTLINE(bugprone-suspicious-missing-comma): the path is one literal, joined
  Daemon d(rapportd({"--scenario", RAPPORT_SOURCE_DIR "/tests/scenarios/daemon_people.toml", "--frames", "400",
                     "--status-socket", sock}));
  StatusClient c;
  ASSERT_TRUE(c.connect(sock, 10s)) << d.log();
  // Waits until DETECTIONS shows `foreground`; returns the last reply.
  const auto wait_for = [&](const std::string& foreground, std::chrono::seconds within) {
    nlohmann::json det;
    const auto end = std::chrono::steady_clock::now() + within;
    while (std::chrono::steady_clock::now() < end) {
      auto j = c.query("?DETECTIONS;", "DETECTIONS");
      if (!j) break;
      det = *j;
      if (det["foreground"] == foreground) break;
      std::this_thread::sleep_for(20ms);
    }
    return det;
  };
  EXPECT_EQ(wait_for("background", 60s)["foreground"], "background") << d.log();
  auto m = c.query(R"(?MOTION={"moving":true};)", "MOTION");
  ASSERT_TRUE(m) << d.log();
  EXPECT_EQ((*m)["moving"], true);
  auto det = wait_for("near_field", 20s);
  EXPECT_EQ(det["foreground"], "near_field") << det.dump();
  EXPECT_EQ(det["moving"], true) << det.dump();
  EXPECT_EQ(det["background_ready"], false) << det.dump();
  m = c.query(R"(?MOTION={"moving":false};)", "MOTION");
  ASSERT_TRUE(m) << d.log();
  EXPECT_EQ((*m)["moving"], false);
  // learn_frames (2 s of frames) later, the relearnt model.
  det = wait_for("background", 60s);
  EXPECT_EQ(det["foreground"], "background") << det.dump();
  EXPECT_EQ(det["moving"], false) << det.dump();
  auto st = c.query("?STATUS;", "STATUS");
  ASSERT_TRUE(st);
  EXPECT_EQ((*st)["detection"]["foreground"], "background") << st->dump();
  d.signal(SIGTERM);
  auto rc = d.wait(60s);
  ASSERT_TRUE(rc) << d.log();
  EXPECT_EQ(*rc, 0) << d.log();
  EXPECT_NE(d.log().find("motion: the robot moves (status socket)"), std::string::npos) << d.log();
  EXPECT_NE(d.log().find("motion: the robot stopped (status socket)"), std::string::npos) << d.log();
  fs::remove_all(dir);
}
