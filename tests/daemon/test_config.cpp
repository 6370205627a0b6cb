#include <gtest/gtest.h>

#include <cstdlib>

#include "rapport/daemon/config.hpp"

using namespace rapport::daemon;

namespace {
Config parse_ok(const std::string& text) {
  auto r = parse_config(text, "test.toml");
  EXPECT_TRUE(r) << r.message();
  return r ? r.value() : Config{};
}
std::string parse_err(const std::string& text) {
  auto r = parse_config(text, "test.toml");
  EXPECT_FALSE(r) << "accepted: " << text;
  return r ? std::string() : r.message();
}
}  // namespace

TEST(Config, ShippedDefaultFileMatchesBuiltInDefaults) {
  auto r = load_config(RAPPORT_SOURCE_DIR "/config/rapportd.toml");
  ASSERT_TRUE(r) << r.message();
  const Config d;
  const Config& c = r.value();
  EXPECT_EQ(c.source.kind, d.source.kind);
  EXPECT_EQ(c.source.scenario, d.source.scenario);
  EXPECT_EQ(c.source.seed, d.source.seed);
  EXPECT_EQ(c.source.realtime_pace, d.source.realtime_pace);
  EXPECT_EQ(c.source.retry_s, d.source.retry_s);
  EXPECT_EQ(c.pipeline.fps, d.pipeline.fps);
  EXPECT_EQ(c.pipeline.ring_buffers, d.pipeline.ring_buffers);
  EXPECT_EQ(c.pipeline.detect_ms, d.pipeline.detect_ms);
  EXPECT_EQ(c.pipeline.tracker_ms, d.pipeline.tracker_ms);
  EXPECT_EQ(c.pipeline.warmup_frames, d.pipeline.warmup_frames);
  EXPECT_EQ(c.realtime.lock_memory, d.realtime.lock_memory);
  EXPECT_EQ(c.realtime.camera.priority, d.realtime.camera.priority);
  EXPECT_EQ(c.realtime.pipeline.cpu, d.realtime.pipeline.cpu);
  EXPECT_EQ(c.status.mode, d.status.mode);
  EXPECT_EQ(c.status.max_clients, d.status.max_clients);
  EXPECT_EQ(c.log_level, d.log_level);
  EXPECT_EQ(c.record.buffers, d.record.buffers);
}

TEST(Config, ReadsEveryKind) {
  Config c = parse_ok(R"(
[source]
kind = "replay"
replay_dir = "/tmp/rec"
replay_pace = "fast"
loop = true
[pipeline]
fps = 10
[realtime.camera]
priority = 40
cpu = 0
[status]
socket = "/tmp/s.sock"
mode = "0600"
[log]
level = "debug"
)");
  EXPECT_EQ(c.source.kind, SourceKind::Replay);
  EXPECT_EQ(c.source.replay_dir, "/tmp/rec");
  EXPECT_FALSE(c.source.replay_recorded_speed);
  EXPECT_TRUE(c.source.replay_loop);
  EXPECT_DOUBLE_EQ(c.pipeline.fps, 10.0);  // an integer is accepted for a float key
  EXPECT_EQ(c.realtime.camera.priority, 40);
  EXPECT_EQ(c.realtime.camera.cpu, 0);
  EXPECT_EQ(c.status.socket, "/tmp/s.sock");
  EXPECT_EQ(c.status.mode, 0600u);
  EXPECT_EQ(c.log_level, LogLevel::Debug);
}

TEST(Config, ErrorsNameFileLineKeyAndReason) {
  std::string e = parse_err("[source]\nkind = \"webcam\"\n");
  EXPECT_NE(e.find("test.toml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("[source] kind"), std::string::npos) << e;
  EXPECT_NE(e.find("synthetic, replay, aravis"), std::string::npos) << e;

  e = parse_err("[pipeline]\nfps = \"fast\"\n");
  EXPECT_NE(e.find("fps: must be a number"), std::string::npos) << e;

  e = parse_err("[pipeline]\nring_buffers = 2\n");
  EXPECT_NE(e.find("ring_buffers: must be between 3 and 32"), std::string::npos) << e;

  e = parse_err("[status]\nsockett = \"x\"\n");
  EXPECT_NE(e.find("test.toml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("sockett: unknown key"), std::string::npos) << e;

  e = parse_err("[realtime.camera]\nprio = 3\n");
  EXPECT_NE(e.find("[realtime.camera] prio: unknown key"), std::string::npos) << e;

  e = parse_err("[nosuch]\n");
  EXPECT_NE(e.find("unknown section or key 'nosuch'"), std::string::npos) << e;

  e = parse_err("[status]\nmode = \"rw\"\n");
  EXPECT_NE(e.find("mode: must be an octal file mode"), std::string::npos) << e;

  e = parse_err("[source\n");
  EXPECT_NE(e.find("test.toml:1:"), std::string::npos) << e;
}

TEST(Config, RejectsBudgetsOverTheFrameBudget) {
  std::string e = parse_err("[pipeline]\nfps = 30\n");  // defaults sum to 60 ms > 33.3 ms
  EXPECT_NE(e.find("exceed the frame budget"), std::string::npos) << e;
  parse_ok("[pipeline]\nfps = 30\ndetect_ms = 5\ntracker_ms = 2\nacquire_ms = 5\ncues_ms = 5\n");
}

TEST(Config, ReplayNeedsADirectory) {
  std::string e = parse_err("[source]\nkind = \"replay\"\n");
  EXPECT_NE(e.find("replay_dir: required"), std::string::npos) << e;
}

TEST(Config, SourceOverride) {
  Config c;
  ASSERT_TRUE(apply_source_override(c, "replay:/data/rec"));
  EXPECT_EQ(c.source.kind, SourceKind::Replay);
  EXPECT_EQ(c.source.replay_dir, "/data/rec");
  ASSERT_TRUE(apply_source_override(c, "synthetic:/x.toml"));
  EXPECT_EQ(c.source.kind, SourceKind::Synthetic);
  EXPECT_EQ(c.source.scenario, "/x.toml");
  EXPECT_FALSE(apply_source_override(c, "replay"));
  EXPECT_FALSE(apply_source_override(c, "usb:0"));
}

TEST(Config, FaultSpec) {
  Config c;
  ASSERT_TRUE(apply_fault(c, "stall-pipeline-after=42"));
  EXPECT_EQ(c.fault.stall_pipeline_after, 42);
  EXPECT_FALSE(apply_fault(c, "stall-pipeline-after="));
  EXPECT_FALSE(apply_fault(c, "stall-pipeline-after=-1"));
  EXPECT_FALSE(apply_fault(c, "crash"));
}

TEST(Config, SocketPathFollowsSystemdRuntimeDirectory) {
  Config c;
  c.status.socket = "/explicit.sock";
  EXPECT_EQ(resolve_socket_path(c), "/explicit.sock");
  c.status.socket.clear();
  setenv("RUNTIME_DIRECTORY", "/run/rapportd", 1);
  EXPECT_EQ(resolve_socket_path(c), "/run/rapportd/status.sock");
  unsetenv("RUNTIME_DIRECTORY");
}
