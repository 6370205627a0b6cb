// rapportd's configuration: the TOML file, command-line overrides, validation.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "rapport/hal/status.hpp"
#include "rapport/perception/people_detector.hpp"
#include "rapport/perception/people_tracker.hpp"

namespace rapport::daemon {

enum class SourceKind : std::uint8_t { Synthetic, Replay, Aravis };
const char* to_string(SourceKind k) noexcept;

enum class LogLevel : std::uint8_t { Error = 3, Warning = 4, Notice = 5, Info = 6, Debug = 7 };
const char* to_string(LogLevel l) noexcept;

struct SourceConfig {
  SourceKind kind = SourceKind::Synthetic;
  std::string scenario;        // synthetic: scenario TOML; empty = built-in default
  std::optional<std::uint64_t> seed;  // synthetic: overrides the scenario's seed
  bool realtime_pace = true;   // synthetic: pace at the scenario fps (false: as fast as possible)
  std::string replay_dir;
  bool replay_recorded_speed = true;
  bool replay_loop = false;
  std::string camera;          // aravis: camera id (empty = first found)
  std::string calibration;     // aravis: calibration YAML
  double retry_s = 2.0;        // reopen a failed source after this long (0 = never)
};

struct PipelineConfig {
  double fps = 15.0;
  int ring_buffers = 4;
  // Stage budgets in ms: acquire, detect, one tracker slot, cues, publish.
  double acquire_ms = 15.0, detect_ms = 15.0, tracker_ms = 5.0, cues_ms = 8.0, publish_ms = 2.0;
  int warmup_frames = 30;      // excluded from the steady-state allocation count
};

struct ThreadRt {
  int priority = 0;  // SCHED_FIFO priority 1..99; 0 keeps SCHED_OTHER
  int cpu = -1;      // pin to this CPU; -1 leaves affinity alone
};

struct RealtimeConfig {
  bool lock_memory = true;
  ThreadRt camera{};
  ThreadRt pipeline{};
};

struct StatusConfig {
  std::string socket;          // empty: $RUNTIME_DIRECTORY/status.sock, else /run/rapportd/status.sock
  unsigned mode = 0660;
  int max_clients = 32;
};

struct RecordConfig {
  std::string dir;             // empty: no recording
  int buffers = 8;             // recorder ring depth; a full ring drops (counted)
};

// Where the Debian package installs the rule bases (conffiles).
inline constexpr const char* kDefaultFuzzyDir = "/etc/rapportd/fuzzy";

// [detection] and [body]: the people-detection stage (thesis Sec. 3.2.1).
struct DetectionSettings {
  bool enabled = true;
  // FST1.fcl and FST2.fcl. Relative paths in a file resolve against the
  // file's folder; the built-in default is the installed rule bases.
  std::string fuzzy_dir = kDefaultFuzzyDir;
  perception::DetectionConfig perception;

  // The robot's camera height (the PeopleBot's and the synthetic world's
  // default) turns the face search's height gate on.
  // A window budget bounds the face search's work per frame. With four
  // windows evaluated at once, 12000 keeps the stage's p99 well inside its
  // slot and raises the 0.7-3 m recall ratio over 8000's; beyond 12000 the
  // budget rarely binds (README "Detection": rapport-eval detect
  // tests/scenarios/detect_*.toml).
  DetectionSettings() {
    perception.faces.camera_height_m = 1.2f;
    perception.faces.max_windows = 12000;
  }
};

// [tracking]: the people tracker (thesis Sec. 3.2.1, Fig. 3.8). Its rule
// bases (FSRI, FSFI, FSC, FSPPDI, FSTI) come from [detection] fuzzy_dir and
// its body model from [body]. Needs detection: tracks start on its faces.
struct TrackingSettings {
  bool enabled = true;
  perception::TrackingConfig perception;
};

struct FaultConfig {
  std::int64_t stall_pipeline_after = -1;  // test only: stall the pipeline after N frames
};

struct Config {
  std::string origin = "<built-in>";  // the file it came from, for messages
  SourceConfig source;
  PipelineConfig pipeline;
  RealtimeConfig realtime;
  StatusConfig status;
  RecordConfig record;
  DetectionSettings detection;
  TrackingSettings tracking;
  LogLevel log_level = LogLevel::Info;
  FaultConfig fault;
  std::int64_t max_frames = -1;       // --frames: stop after N processed frames
};

// Parses and validates a TOML file. Unknown keys are errors, so a typo never
// silently falls back to a default. Messages name file, key and reason.
Result<Config> load_config(const std::string& path);
Result<Config> parse_config(std::string_view toml_text, const std::string& origin);

// Applies `--source synthetic|replay:DIR|aravis[:ID]`.
Status apply_source_override(Config& config, const std::string& spec);
// Applies `--fault NAME=VALUE` (test-only fault injection).
Status apply_fault(Config& config, const std::string& spec);

Status validate(const Config& config);

// The status socket path: configured, else $RUNTIME_DIRECTORY (systemd), else
// /run/rapportd when writable, else $XDG_RUNTIME_DIR/rapportd.
std::string resolve_socket_path(const Config& config);

}  // namespace rapport::daemon
