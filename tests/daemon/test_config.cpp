#include <gtest/gtest.h>

#include <cstdlib>

#include "rapport/daemon/config.hpp"
#include "rapport/daemon/drivers.hpp"
#include "rapport/drivers/camera/replay/driver.hpp"
#include "rapport/drivers/camera/synthetic/driver.hpp"
#include "rapport/drivers/link/serial/driver.hpp"

using namespace rapport::daemon;
using rapport::Status;
using rapport::drivers::ReplayOptions;
using rapport::drivers::synthetic::Pacing;
using SyntheticOptions = rapport::drivers::synthetic::SyntheticDriver::Options;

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
  EXPECT_EQ(c.source.retry_s, d.source.retry_s);
  const auto& cs = c.source.options_of<SyntheticOptions>("synthetic");
  const auto& ds = d.source.options_of<SyntheticOptions>("synthetic");
  EXPECT_EQ(cs.scenario, ds.scenario);
  EXPECT_EQ(cs.source.seed, ds.source.seed);
  EXPECT_EQ(cs.source.pacing, ds.source.pacing);
  const auto& cr = c.source.options_of<ReplayOptions>("replay");
  const auto& dr = d.source.options_of<ReplayOptions>("replay");
  EXPECT_EQ(cr.dir, dr.dir);
  EXPECT_EQ(cr.pace, dr.pace);
  EXPECT_EQ(cr.loop, dr.loop);
  EXPECT_EQ(c.link.kind, d.link.kind);
  EXPECT_EQ(c.link.retry_s, d.link.retry_s);
  using rapport::drivers::link::SerialOptions;
  const auto& cl = c.link.options_of<SerialOptions>("serial");
  const auto& dl = d.link.options_of<SerialOptions>("serial");
  EXPECT_EQ(cl.device, dl.device);
  EXPECT_EQ(cl.baud, dl.baud);
  EXPECT_EQ(cl.parity, dl.parity);
  EXPECT_EQ(c.pipeline.budget.fps, d.pipeline.budget.fps);
  EXPECT_EQ(c.pipeline.ring_buffers, d.pipeline.ring_buffers);
  EXPECT_EQ(c.pipeline.budget.stage_budget_ms, d.pipeline.budget.stage_budget_ms);
  EXPECT_EQ(c.pipeline.warmup_frames, d.pipeline.warmup_frames);
  EXPECT_EQ(c.realtime.lock_memory, d.realtime.lock_memory);
  EXPECT_EQ(c.realtime.camera.priority, d.realtime.camera.priority);
  EXPECT_EQ(c.realtime.pipeline.cpu, d.realtime.pipeline.cpu);
  EXPECT_EQ(c.status.mode, d.status.mode);
  EXPECT_EQ(c.status.max_clients, d.status.max_clients);
  EXPECT_EQ(c.log_level, d.log_level);
  EXPECT_EQ(c.record.buffers, d.record.buffers);
  EXPECT_EQ(c.cues.face_method, d.cues.face_method);
  // [detection] and [body], except fuzzy_dir: the file names its own folder.
  const auto& cp = c.detection.perception;
  const auto& dp = d.detection.perception;
  EXPECT_EQ(c.detection.enabled, d.detection.enabled);
  EXPECT_EQ(c.detection.fuzzy_dir, RAPPORT_SOURCE_DIR "/config/fuzzy");
  EXPECT_EQ(cp.faces.cascade_path, dp.faces.cascade_path);
  EXPECT_EQ(cp.stereo.matcher, dp.stereo.matcher);
  EXPECT_EQ(cp.stereo.num_disparities, dp.stereo.num_disparities);
  EXPECT_EQ(cp.stereo.block_size, dp.stereo.block_size);
  EXPECT_EQ(cp.stereo.uniqueness_ratio, dp.stereo.uniqueness_ratio);
  EXPECT_EQ(cp.stereo.texture_threshold, dp.stereo.texture_threshold);
  EXPECT_EQ(cp.background.learn_frames, dp.background.learn_frames);
  EXPECT_EQ(cp.faces.scale_factor, dp.faces.scale_factor);
  EXPECT_EQ(cp.faces.min_neighbours, dp.faces.min_neighbours);
  EXPECT_EQ(cp.faces.min_distance_m, dp.faces.min_distance_m);
  EXPECT_EQ(cp.faces.max_distance_m, dp.faces.max_distance_m);
  EXPECT_EQ(cp.faces.depth_gate, dp.faces.depth_gate);
  EXPECT_EQ(cp.faces.upscale_small_faces, dp.faces.upscale_small_faces);
  EXPECT_EQ(cp.faces.camera_height_m, dp.faces.camera_height_m);
  EXPECT_EQ(cp.faces.max_windows, dp.faces.max_windows);
  EXPECT_EQ(cp.faces.width_tolerance, dp.faces.width_tolerance);
  EXPECT_EQ(cp.faces.face_height_min_m, dp.faces.face_height_min_m);
  EXPECT_EQ(cp.faces.face_height_max_m, dp.faces.face_height_max_m);
  EXPECT_EQ(cp.alpha1, dp.alpha1);
  EXPECT_EQ(cp.alpha2, dp.alpha2);
  EXPECT_EQ(cp.dist_new_face_m, dp.dist_new_face_m);
  EXPECT_EQ(cp.silhouette.depth_tolerance_m, dp.silhouette.depth_tolerance_m);
  EXPECT_EQ(cp.body.head_width_m, dp.body.head_width_m);
  EXPECT_EQ(cp.body.head_height_m, dp.body.head_height_m);
  EXPECT_EQ(cp.body.torso_width_m, dp.body.torso_width_m);
  EXPECT_EQ(cp.body.torso_height_m, dp.body.torso_height_m);
  EXPECT_EQ(cp.body.head_to_torso_m, dp.body.head_to_torso_m);
}

TEST(Config, DetectionAndBody) {
  Config c = parse_ok(R"(
[detection]
matcher = "sgbm"
fuzzy_dir = "rules"
cascade = "/usr/share/opencv4/lbpcascades/lbpcascade_frontalface_improved.xml"
alpha1 = 0.7
dist_new_face_m = 0.3
[body]
torso_width_m = 0.45
)");
  EXPECT_EQ(c.detection.perception.stereo.matcher, rapport::perception::StereoConfig::Matcher::SemiGlobal);
  EXPECT_EQ(c.detection.fuzzy_dir, "rules");  // test.toml is in the current folder
  EXPECT_FLOAT_EQ(c.detection.perception.alpha1, 0.7f);
  EXPECT_FLOAT_EQ(c.detection.perception.dist_new_face_m, 0.3f);
  EXPECT_FLOAT_EQ(c.detection.perception.body.torso_width_m, 0.45f);
  auto r = parse_config("[detection]\nfuzzy_dir = \"f\"\n", "/etc/x/rapportd.toml");
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r.value().detection.fuzzy_dir, "/etc/x/f");
  EXPECT_EQ(Config{}.detection.fuzzy_dir, kDefaultFuzzyDir);

  std::string e = parse_err("[detection]\nmatcher = \"census\"\n");
  EXPECT_NE(e.find("test.toml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("[detection] matcher: must be one of sad, bm, sgbm"), std::string::npos) << e;
  e = parse_err("[detection]\nalpha2 = 1.5\n");
  EXPECT_NE(e.find("alpha2: must be between 0 and 1"), std::string::npos) << e;
  e = parse_err("[detection]\nnum_disparities = 40\n");  // in range but not a multiple of 16
  EXPECT_NE(e.find("[detection] stereo:"), std::string::npos) << e;
  e = parse_err("[detection]\nmin_distance_m = 4\nmax_distance_m = 3\n");
  EXPECT_NE(e.find("min_distance_m must be below max_distance_m"), std::string::npos) << e;
  e = parse_err("[body]\nneck_m = 0.1\n");
  EXPECT_NE(e.find("[body] neck_m: unknown key"), std::string::npos) << e;
  // Disabled detection skips its validation: nothing of it will run.
  c = parse_ok("[detection]\nenabled = false\nnum_disparities = 40\n");
  EXPECT_FALSE(c.detection.enabled);
}

TEST(Config, ReadsEveryKind) {
  Config c = parse_ok(R"(
[source]
kind = "replay"
[source.replay]
dir = "/tmp/rec"
pace = "fast"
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
  EXPECT_EQ(c.source.kind, "replay");
  const auto& replay = c.source.options_of<ReplayOptions>("replay");
  EXPECT_EQ(replay.dir, "/tmp/rec");
  EXPECT_EQ(replay.pace, ReplayOptions::Pace::Fast);
  EXPECT_TRUE(replay.loop);
  EXPECT_DOUBLE_EQ(c.pipeline.budget.fps, 10.0);  // an integer is accepted for a float key
  EXPECT_EQ(c.realtime.camera.priority, 40);
  EXPECT_EQ(c.realtime.camera.cpu, 0);
  EXPECT_EQ(c.status.socket, "/tmp/s.sock");
  EXPECT_EQ(c.status.mode, 0600u);
  EXPECT_EQ(c.log_level, LogLevel::Debug);
}

TEST(Config, ErrorsNameFileLineKeyAndReason) {
  std::string e = parse_err("[pipeline]\nfps = \"fast\"\n");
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
  EXPECT_NE(e.find("[source.replay] dir: required"), std::string::npos) << e;
  // Only the chosen driver's requirements count.
  parse_ok("[source]\nkind = \"synthetic\"\n[source.replay]\nloop = true\n");
}

TEST(Config, CuesFaceMethod) {
  EXPECT_EQ(parse_ok("").cues.face_method, "cnn");
  EXPECT_EQ(parse_ok("[cues]\nface_method = \"pca_svm\"\n").cues.face_method, "pca_svm");
  const std::string e = parse_err("[cues]\nface_method = \"hog\"\n");
  EXPECT_NE(e.find("test.toml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("face_method: must be \"cnn\" or \"pca_svm\""), std::string::npos) << e;
}

TEST(Config, CuesSmoothing) {
  const Config d = parse_ok("");
  EXPECT_EQ(d.cues.smoothing.attention_alpha, 0.8);
  EXPECT_EQ(d.cues.smoothing.arms_delta, 0.8);
  EXPECT_EQ(d.cues.smoothing.head_motion_alpha, 0.8);
  EXPECT_FALSE(d.cues.gate_on_interest);
  const Config c =
      parse_ok("[cues]\nattention_alpha = 0.5\narms_delta = 0\nhead_motion_alpha = 0.3\ngate_on_interest = true\n");
  EXPECT_EQ(c.cues.smoothing.attention_alpha, 0.5);
  EXPECT_EQ(c.cues.smoothing.arms_delta, 0.0);
  EXPECT_EQ(c.cues.smoothing.head_motion_alpha, 0.3);
  EXPECT_TRUE(c.cues.gate_on_interest);
  for (const char* bad : {"attention_alpha = 1.0", "attention_alpha = -0.1", "arms_delta = 2", "arms_delta = \"high\"",
                          "head_motion_alpha = 1", "gate_on_interest = 1"}) {
    const std::string e = parse_err(std::string("[cues]\n") + bad + "\n");
    EXPECT_NE(e.find("test.toml:2:"), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << e;
  }
}

TEST(Config, EachDriverReadsItsOwnTable) {
  Config c = parse_ok(R"(
[source]
retry_s = 0.5
[source.synthetic]
scenario = "/s.toml"
seed = 7
pace = "fast"
[source.replay]
dir = "/r"
)");
  EXPECT_EQ(c.source.kind, "synthetic");
  EXPECT_DOUBLE_EQ(c.source.retry_s, 0.5);
  const auto& synth = c.source.options_of<SyntheticOptions>("synthetic");
  EXPECT_EQ(synth.scenario, "/s.toml");
  EXPECT_EQ(synth.source.seed, 7u);
  EXPECT_EQ(synth.source.pacing, Pacing::AsFastAsPossible);
  EXPECT_EQ(c.source.options_of<ReplayOptions>("replay").dir, "/r");

  // A driver's unknown key or bad value: file, line, column, its table, the key.
  std::string e = parse_err("[source.replay]\ndir = \"/r\"\nloops = true\n");
  EXPECT_NE(e.find("test.toml:3:9: [source.replay] loops: unknown key"), std::string::npos) << e;
  e = parse_err("[source.synthetic]\nscenery = \"x\"\n");
  EXPECT_NE(e.find("test.toml:2:11: [source.synthetic] scenery: unknown key"), std::string::npos) << e;
  e = parse_err("[source.synthetic]\npace = \"slow\"\n");
  EXPECT_NE(e.find("test.toml:2:8: [source.synthetic] pace: must be one of realtime, fast (got 'slow')"),
            std::string::npos)
      << e;
  e = parse_err("[source.synthetic]\nseed = -3\n");
  EXPECT_NE(e.find("[source.synthetic] seed: must be between 0 and"), std::string::npos) << e;
  e = parse_err("[source.replay]\nloop = 1\n");
  EXPECT_NE(e.find("[source.replay] loop: must be true or false"), std::string::npos) << e;
  if (source_table().find("aravis")) {
    e = parse_err("[source.aravis]\ncamera = \"cam\"\nexposure = 3\n");
    EXPECT_NE(e.find("test.toml:3:12: [source.aravis] exposure: unknown key"), std::string::npos) << e;
  }
  if (source_table().find("dc1394")) {
    e = parse_err("[source.dc1394]\nleft_byte = 2\n");
    EXPECT_NE(e.find("test.toml:2:13: [source.dc1394] left_byte: must be between 0 and 1"), std::string::npos) << e;
    e = parse_err("[source.dc1394]\ndemosaic = \"vng\"\n");
    EXPECT_NE(e.find("[source.dc1394] demosaic: must be one of bilinear, edge_aware (got 'vng')"), std::string::npos)
        << e;
    e = parse_err("[source]\nkind = \"dc1394\"\n[source.dc1394]\nlayout = \"pair\"\nguid_left = \"a1\"\n");
    EXPECT_NE(e.find("[source.dc1394] a pair needs guid_left and guid_right"), std::string::npos) << e;
  }
  // The old flat keys are gone from [source].
  e = parse_err("[source]\nreplay_dir = \"/r\"\n");
  EXPECT_NE(e.find("test.toml:2:14: [source] replay_dir: unknown key"), std::string::npos) << e;
}

TEST(Config, UnknownKindsListTheRegisteredDrivers) {
  std::string e = parse_err("[source]\nkind = \"webcam\"\n");
  EXPECT_NE(e.find("test.toml:2:8: [source] kind: must be one of " + source_table().names() + " (got 'webcam')"),
            std::string::npos)
      << e;
  e = parse_err("[source.webcam]\nid = 0\n");
  EXPECT_NE(e.find("test.toml:1:1: [source] webcam: no such source driver in this build (known: " +
                   source_table().names() + ")"),
            std::string::npos)
      << e;
  e = parse_err("[source]\nsynthetic = 3\n");
  EXPECT_NE(e.find("[source] synthetic: must be a table"), std::string::npos) << e;
}

TEST(Config, Link) {
  Config c = parse_ok("");
  EXPECT_EQ(c.link.kind, "none");
  EXPECT_EQ(link_table().names(), "none, serial, can");
  c = parse_ok("[link]\nkind = \"none\"\nretry_s = 5\n");
  EXPECT_EQ(c.link.kind, "none");
  EXPECT_DOUBLE_EQ(c.link.retry_s, 5.0);
  auto link = make_link(c);
  ASSERT_TRUE(link) << link.message();
  EXPECT_EQ(link.value(), nullptr);  // no link, so no link thread

  // A link the build has no driver for is unknown.
  std::string e = parse_err("[link]\nkind = \"ethercat\"\n");
  EXPECT_NE(e.find("test.toml:2:8: [link] kind: must be one of none, serial, can (got 'ethercat')"), std::string::npos)
      << e;
  e = parse_err("[link.none]\nport = 1\n");
  EXPECT_NE(e.find("test.toml:2:8: [link.none] port: unknown key"), std::string::npos) << e;
  e = parse_err("[link.ethercat]\nbitrate = 500000\n");
  EXPECT_NE(e.find("[link] ethercat: no such link driver in this build (known: none, serial, can)"), std::string::npos)
      << e;
  e = parse_err("[link]\nretry_s = -1\n");
  EXPECT_NE(e.find("[link] retry_s: must be between 0 and 3600"), std::string::npos) << e;
}

TEST(Config, LinkSerial) {
  using rapport::drivers::link::SerialOptions;
  Config c =
      parse_ok("[link]\nkind = \"serial\"\n[link.serial]\ndevice = \"/dev/ttyS1\"\nbaud = 115200\nparity = \"odd\"\n");
  EXPECT_EQ(c.link.kind, "serial");
  const auto& o = c.link.options_of<SerialOptions>("serial");
  EXPECT_EQ(o.device, "/dev/ttyS1");
  EXPECT_EQ(o.baud, 115200);
  EXPECT_EQ(o.parity, SerialOptions::Parity::Odd);
  auto link = make_link(c);
  ASSERT_TRUE(link) << link.message();
  ASSERT_NE(link.value(), nullptr);
  EXPECT_EQ(link.value()->kind(), "serial");
  // Defaults: PeopleBot's 9600 8N1.
  const Config defaults = parse_ok("[link]\nkind = \"serial\"\n");
  const auto& d = defaults.link.options_of<SerialOptions>("serial");
  EXPECT_EQ(d.baud, 9600);
  EXPECT_EQ(d.parity, SerialOptions::Parity::None);

  std::string e = parse_err("[link.serial]\ndevice = \"/dev/ttyS0\"\nspeed = 9600\n");
  EXPECT_NE(e.find("test.toml:3:9: [link.serial] speed: unknown key"), std::string::npos) << e;
  e = parse_err("[link.serial]\nbaud = 9601\n");
  EXPECT_NE(e.find("test.toml:2:8: [link.serial] baud: must be one of 1200, 2400"), std::string::npos) << e;
  e = parse_err("[link.serial]\nbaud = \"fast\"\n");
  EXPECT_NE(e.find("test.toml:2:8: [link.serial] baud: must be"), std::string::npos) << e;
  e = parse_err("[link.serial]\nparity = \"mark\"\n");
  EXPECT_NE(e.find("test.toml:2:10: [link.serial] parity: must be one of none, even, odd"), std::string::npos) << e;
  e = parse_err("[link]\nkind = \"serial\"\n[link.serial]\ndevice = \"\"\n");
  EXPECT_NE(e.find("[link.serial] device: required when kind = \"serial\""), std::string::npos) << e;
}

TEST(Config, SourceOverride) {
  Config c;
  ASSERT_TRUE(apply_source_override(c, "replay:/data/rec"));
  EXPECT_EQ(c.source.kind, "replay");
  EXPECT_EQ(c.source.options_of<ReplayOptions>("replay").dir, "/data/rec");
  ASSERT_TRUE(apply_source_override(c, "synthetic:/x.toml"));
  EXPECT_EQ(c.source.kind, "synthetic");
  EXPECT_EQ(c.source.options_of<SyntheticOptions>("synthetic").scenario, "/x.toml");
  ASSERT_TRUE(apply_source_override(c, "synthetic"));  // no ARG keeps the scenario
  EXPECT_EQ(c.source.options_of<SyntheticOptions>("synthetic").scenario, "/x.toml");
  Status s = apply_source_override(c, "replay");
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("--source 'replay': needs a directory"), std::string::npos) << s.message();
  EXPECT_FALSE(apply_source_override(c, "replay:"));
  s = apply_source_override(c, "usb:0");
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("unknown source 'usb' (known: " + source_table().names() + ")"), std::string::npos)
      << s.message();
  EXPECT_EQ(c.source.kind, "synthetic");  // a failed override changes nothing

  // The file's options for a driver survive choosing it on the command line.
  auto r = parse_config("[source.replay]\nloop = true\n", "test.toml");
  ASSERT_TRUE(r) << r.message();
  c = r.value();
  ASSERT_TRUE(apply_source_override(c, "replay:/rec"));
  EXPECT_TRUE(c.source.options_of<ReplayOptions>("replay").loop);
  EXPECT_TRUE(validate(c)) << validate(c).message();

  // --fast: every self-paced source stops pacing.
  apply_fast(c);
  EXPECT_EQ(c.source.options_of<ReplayOptions>("replay").pace, ReplayOptions::Pace::Fast);
  EXPECT_EQ(c.source.options_of<SyntheticOptions>("synthetic").source.pacing, Pacing::AsFastAsPossible);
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
