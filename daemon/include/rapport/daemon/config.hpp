// rapportd's configuration: the TOML file, command-line overrides, validation.
#pragma once

#include <any>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "rapport/hal/status.hpp"
#include "rapport/perception/cues/cue.hpp"
#include "rapport/perception/detection/people_detector.hpp"
#include "rapport/perception/tracking/people_tracker.hpp"
#include "rapport/realtime/budget_scheduler.hpp"

namespace rapport::daemon {

enum class LogLevel : std::uint8_t { Error = 3, Warning = 4, Notice = 5, Info = 6, Debug = 7 };
const char* to_string(LogLevel l) noexcept;

// Which driver of a table runs (rapport/daemon/drivers.hpp), and the options
// of every driver in it, read from [<section>.NAME]. All of them, not just
// the chosen one's, so `--source replay:DIR` still plays the file's
// [source.replay] loop setting.
struct DriverChoice {
  std::string kind;
  std::map<std::string, std::any, std::less<>> options;  // by driver name

  // Driver `name`'s options as its Options type; throws std::bad_any_cast
  // for a wrong type or a name not in the table (tests and tools only).
  template <typename Options>
  const Options& options_of(std::string_view name) const {
    const auto it = options.find(name);
    return std::any_cast<const Options&>(it == options.end() ? kNoOptions : it->second);
  }
  template <typename Options>
  Options& options_of(std::string_view name) {
    return const_cast<Options&>(static_cast<const DriverChoice&>(*this).options_of<Options>(name));
  }

 private:
  static inline const std::any kNoOptions;
};

// [source] and its [source.NAME] tables.
struct SourceConfig : DriverChoice {
  SourceConfig();        // kind "synthetic", every source at its defaults
  double retry_s = 0.5;  // reopen a failed source after this long (0 = never)
};

// [link] and its [link.NAME] tables: the robot controller's link.
struct LinkConfig : DriverChoice {
  LinkConfig();          // kind "none": no link, no link thread
  double retry_s = 0.5;  // reopen a failed link after this long (0 = never)
};

struct PipelineConfig {
  realtime::BudgetConfig budget;  // fps and the stage budgets
  int ring_buffers = 4;
  int warmup_frames = 30;  // excluded from the steady-state allocation count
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
  std::string socket;  // empty: $RUNTIME_DIRECTORY/status.sock, else /run/rapportd/status.sock
  unsigned mode = 0660;
  int max_clients = 32;
  double idle_timeout_s = 10.0;  // a client that sends nothing is closed after it; 0: never
};

struct RecordConfig {
  std::string dir;  // empty: no recording
  int buffers = 8;  // recorder ring depth; a full ring drops (counted)
};

// An empty fuzzy_dir: the rule bases of config/fuzzy compiled into the
// binary, so the built-in defaults run from a build tree and from the
// package alike. The package's rapportd.toml points at its conffiles in
// /etc/rapportd/fuzzy instead, which an operator may edit.
inline constexpr const char* kDefaultFuzzyDir = "";

// [detection] and [body]: the people-detection stage (thesis Sec. 3.2.1).
struct DetectionSettings {
  bool enabled = true;
  // FST1.fcl and FST2.fcl (and the tracker's). Relative paths in a file
  // resolve against the file's folder; "" is the built-in rule bases.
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

// [cues]: the per-person cues (thesis chapters 4-5).
struct CueSettings {
  // The trained models (rapport-train's directories: pose/, smile/,
  // face-cnn/). Relative paths in a file resolve against its folder; "" is
  // the models of config/models compiled into the binary.
  std::string models_dir;
  // How the face cue estimates pose and smile (learning::FaceMethod).
  std::string face_method = "cnn";
  perception::cues::Smoothing smoothing;  // attention_alpha, arms_delta, head_motion_alpha
  bool gate_on_interest = false;          // perception::cues::CueSetup::gate_on_interest
};

struct Config {
  std::string origin = "<built-in>";  // the file it came from, for messages
  SourceConfig source;
  LinkConfig link;
  PipelineConfig pipeline;
  RealtimeConfig realtime;
  StatusConfig status;
  RecordConfig record;
  DetectionSettings detection;
  TrackingSettings tracking;
  CueSettings cues;
  LogLevel log_level = LogLevel::Info;
  FaultConfig fault;
  std::int64_t max_frames = -1;  // --frames: stop after N processed frames
};

// Parses and validates a TOML file. Unknown keys are errors, so a typo never
// silently falls back to a default. Messages name file, key and reason.
Result<Config> load_config(const std::string& path);
Result<Config> parse_config(std::string_view toml_text, const std::string& origin);
// A problem found after parsing ("[source.replay] dir: ..."), placed as
// parse_config places its own: FILE:LINE:COL: at the key it names in the
// file c came from.
std::string locate_config_error(const Config& c, const std::string& message);

// Applies `--source NAME[:ARG]`: selects that source and hands it ARG.
Status apply_source_override(Config& config, const std::string& spec);
// Applies `--fast`: every source that paces itself runs as fast as possible.
void apply_fast(Config& config);
// Applies `--fault NAME=VALUE` (test-only fault injection).
Status apply_fault(Config& config, const std::string& spec);

Status validate(const Config& config);

// The status socket path: configured, else $RUNTIME_DIRECTORY (systemd), else
// /run/rapportd when writable, else $XDG_RUNTIME_DIR/rapportd.
std::string resolve_socket_path(const Config& config);

}  // namespace rapport::daemon
