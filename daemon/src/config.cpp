#include "rapport/daemon/config.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>
#include <vector>

#include <toml++/toml.h>

#include "config_section.hpp"
#include "rapport/daemon/drivers.hpp"
#include "rapport/daemon/protocol.hpp"
#include "rapport/hal/text_file.hpp"

namespace rapport::daemon {

const char* to_string(LogLevel l) noexcept {
  switch (l) {
    case LogLevel::Error: return "error";
    case LogLevel::Warning: return "warning";
    case LogLevel::Notice: return "notice";
    case LogLevel::Info: return "info";
    case LogLevel::Debug: return "debug";
  }
  return "?";
}

namespace {

using detail::Section;

std::string read_thread_rt(Section& parent, const char* key, ThreadRt& rt, const std::string& origin) {
  const toml::table* t = parent.subtable(key);
  if (!t) return {};
  Section sub(t, std::string("realtime.") + key, origin);
  sub.get_in("priority", rt.priority, 0, 99);
  sub.get_in("cpu", rt.cpu, -1, 1023);
  return sub.finish();
}

// [source] or [link]: `kind`, the common `retry_s`, and each driver's own
// [SECTION.NAME] table, parsed by that driver.
template <typename Device>
std::string read_drivers(const toml::table& root, const std::string& origin, const DriverTable<Device>& table,
                         DriverChoice& choice, double& retry_s) {
  const std::string section(table.section());
  Section s(root, section, origin);
  std::vector<std::string_view> names;
  for (const auto& e : table.entries()) names.push_back(e.name);
  const int kind = s.get_choice("kind", names);
  if (kind >= 0) choice.kind = names[static_cast<std::size_t>(kind)];
  s.get_in("retry_s", retry_s, 0.0, 3600.0);
  for (const auto& e : table.entries()) {
    const toml::table* t = s.subtable(e.name);
    if (!t || s.failed()) continue;
    const std::string name(e.name);
    std::string dotted = section;
    (dotted += '.') += name;
    Section sub(t, dotted, origin);
    e.parse(sub, choice.options[name]);
    if (std::string err = sub.finish(); !err.empty()) return err;
  }
  // A table for a driver this build lacks says so, not just "unknown key".
  if (const toml::table* t = s.table(); t && !s.failed())
    for (const auto& [k, v] : *t)
      if (v.is_table() && !s.known(k.str()))
        s.fail(v, std::string(k.str()), "no such " + section + " driver in this build (known: " + table.names() + ")");
  return s.finish();
}

}  // namespace

namespace detail {

std::string located(const toml::table& root, const std::string& origin, const std::string& message) {
  const auto close = message.find(']');
  if (message.empty() || message[0] != '[' || close == std::string::npos) return origin + ": " + message;
  const toml::node* section = root.at_path(std::string_view(message).substr(1, close - 1)).node();
  if (!section || !section->is_table()) return origin + ": " + message;
  const toml::source_region* at = &section->source();
  // The first word of the message that is a key of the section.
  for (std::size_t i = close + 1; i < message.size();) {
    const auto word = [](char ch) { return (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_'; };
    if (!word(message[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < message.size() && word(message[j])) ++j;
    if (const toml::node* n = section->as_table()->get(std::string_view(message).substr(i, j - i))) {
      at = &n->source();
      break;
    }
    i = j;
  }
  if (at->begin.line == 0) return origin + ": " + message;  // a table only implied by a dotted name
  return origin + ":" + std::to_string(at->begin.line) + ":" + std::to_string(at->begin.column) + ": " + message;
}

}  // namespace detail

std::string locate_config_error(const Config& c, const std::string& message) {
  if (c.origin.empty() || c.origin.front() == '<') return c.origin + ": " + message;
  auto text = hal::read_text_file(c.origin);
  if (!text) return c.origin + ": " + message;
  try {
    return detail::located(toml::parse(text.value(), c.origin), c.origin, message);
  } catch (const toml::parse_error&) {
    return c.origin + ": " + message;  // changed since it was read
  }
}

Result<Config> parse_config(std::string_view text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << origin << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    return Result<Config>::error(m.str());
  }

  Config c;
  c.origin = origin;
  const std::set<std::string> sections = {"source", "link",      "pipeline", "realtime", "status", "log",
                                          "record", "detection", "body",     "tracking", "cues"};
  for (const auto& [k, v] : root) {
    if (!sections.count(std::string(k.str()))) {
      std::ostringstream m;
      m << origin << ":" << v.source().begin.line << ":" << v.source().begin.column << ": unknown section or key '"
        << k.str() << "'";
      return Result<Config>::error(m.str());
    }
  }

  std::string err;
  err = read_drivers(root, origin, source_table(), c.source, c.source.retry_s);
  if (err.empty()) err = read_drivers(root, origin, link_table(), c.link, c.link.retry_s);
  if (err.empty()) {
    Section s(root, "pipeline", origin);
    realtime::BudgetConfig& b = c.pipeline.budget;
    const auto ms = [&b](realtime::Stage st) -> double& { return b.stage_budget_ms[static_cast<std::size_t>(st)]; };
    s.get_in("fps", b.fps, 1.0, 120.0);
    s.get_in("ring_buffers", c.pipeline.ring_buffers, 3, 32);
    s.get_in("acquire_ms", ms(realtime::Stage::Acquire), 0.0, 1000.0);
    s.get_in("detect_ms", ms(realtime::Stage::Detect), 0.0, 1000.0);
    // One budget for every tracker slot.
    s.get_in("tracker_ms", ms(realtime::Stage::Track0), 0.0, 1000.0);
    for (int k = 1; k < realtime::kTrackerSlots; ++k) ms(realtime::tracker_stage(k)) = ms(realtime::Stage::Track0);
    s.get_in("cues_ms", ms(realtime::Stage::Cues), 0.0, 1000.0);
    s.get_in("publish_ms", ms(realtime::Stage::Publish), 0.0, 1000.0);
    s.get_in("warmup_frames", c.pipeline.warmup_frames, 0, 100000);
    err = s.finish();
  }
  if (err.empty()) {
    Section s(root, "realtime", origin);
    s.get("lock_memory", c.realtime.lock_memory);
    err = read_thread_rt(s, "camera", c.realtime.camera, origin);
    if (err.empty()) err = read_thread_rt(s, "pipeline", c.realtime.pipeline, origin);
    if (err.empty()) err = s.finish();
  }
  if (err.empty()) {
    Section s(root, "status", origin);
    s.get("socket", c.status.socket);
    std::string mode;
    s.get("mode", mode);
    if (!mode.empty()) {
      char* end = nullptr;
      unsigned long m = std::strtoul(mode.c_str(), &end, 8);
      if (*end != '\0' || m > 0777)
        err = origin + ": [status] mode: must be an octal file mode such as \"0660\" (got '" + mode + "')";
      else c.status.mode = static_cast<unsigned>(m);
    }
    s.get_in("max_clients", c.status.max_clients, 1, 1024);
    s.get_in("idle_timeout_s", c.status.idle_timeout_s, 0.0, 3600.0);
    if (err.empty()) err = s.finish();
  }
  if (err.empty()) {
    Section s(root, "log", origin);
    int lvl = s.get_choice("level", {"error", "warning", "notice", "info", "debug"});
    if (lvl >= 0) c.log_level = static_cast<LogLevel>(lvl + 3);
    err = s.finish();
  }
  if (err.empty()) {
    Section s(root, "record", origin);
    s.get("dir", c.record.dir);
    s.get_in("buffers", c.record.buffers, 3, 32);
    err = s.finish();
  }
  if (err.empty()) err = detail::read_detection(root, origin, c);
  if (err.empty()) err = detail::read_tracking(root, origin, c);
  if (err.empty()) err = detail::read_cues(root, origin, c);
  if (!err.empty()) return Result<Config>::error(err);
  if (auto v = validate(c); !v) return Result<Config>::error(detail::located(root, origin, v.message()));
  return c;
}

Result<Config> load_config(const std::string& path) {
  auto text = hal::read_text_file(path);
  if (!text) return text.status();
  return parse_config(text.value(), path);
}

Status validate(const Config& c) {
  const realtime::BudgetConfig& b = c.pipeline.budget;
  if (!b.valid()) {
    double sum = 0.0;
    for (double v : b.stage_budget_ms) sum += v;
    std::ostringstream m;
    m << "[pipeline] stage budgets (acquire + detect + " << realtime::kTrackerSlots
      << " x tracker + cues + publish = " << sum << " ms) exceed the frame budget 1000/fps = " << 1000.0 / b.fps
      << " ms";
    return Status::error(m.str());
  }
  if (c.detection.enabled) {
    if (auto s = c.detection.perception.validate(); !s) return Status::error("[detection] " + s.message());
  }
  if (c.tracking.enabled) {
    if (auto s = c.tracking.perception.validate(); !s) return Status::error("[tracking] " + s.message());
  }
  if (auto s = source_table().check(c.source); !s) return s;
  if (auto s = link_table().check(c.link); !s) return s;
  if (c.realtime.camera.cpu >= 0 && c.realtime.camera.cpu >= static_cast<int>(sysconf(_SC_NPROCESSORS_CONF)))
    return Status::error("[realtime.camera] cpu: no such CPU on this machine");
  if (c.realtime.pipeline.cpu >= 0 && c.realtime.pipeline.cpu >= static_cast<int>(sysconf(_SC_NPROCESSORS_CONF)))
    return Status::error("[realtime.pipeline] cpu: no such CPU on this machine");
  return Status::ok();
}

Status apply_source_override(Config& c, const std::string& spec) { return source_table().select(c.source, spec); }

void apply_fast(Config& c) { source_table().run_fast(c.source); }

Status apply_fault(Config& c, const std::string& spec) {
  const auto eq = spec.find('=');
  const std::string name = spec.substr(0, eq);
  const std::string value = eq == std::string::npos ? "" : spec.substr(eq + 1);
  if (name == "stall-pipeline-after") {
    char* end = nullptr;
    long long n = std::strtoll(value.c_str(), &end, 10);
    if (value.empty() || *end != '\0' || n < 0)
      return Status::error("--fault stall-pipeline-after=N needs a frame count N >= 0");
    c.fault.stall_pipeline_after = n;
    return Status::ok();
  }
  return Status::error("--fault: unknown fault '" + name + "' (known: stall-pipeline-after=N)");
}

std::string resolve_socket_path(const Config& c) {
  if (!c.status.socket.empty()) return c.status.socket;
  if (const char* rd = std::getenv("RUNTIME_DIRECTORY"); rd && *rd) {
    std::string dir(rd);
    dir = dir.substr(0, dir.find(':'));  // systemd may list several
    return dir + "/status.sock";
  }
  if (::access("/run", W_OK) == 0) return std::string(protocol::kDefaultSocket);
  if (const char* xdg = std::getenv("XDG_RUNTIME_DIR"); xdg && *xdg) return std::string(xdg) + "/rapportd/status.sock";
  return "/tmp/rapportd/status.sock";
}

}  // namespace rapport::daemon
