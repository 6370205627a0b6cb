// rapportd: the supervisor. The main thread owns signals, sd_notify and the
// watchdog; the work happens on the camera, pipeline and status threads.
#include <signal.h>
#include <sysexits.h>
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <thread>

#include <CLI/CLI.hpp>

#include "link_thread.hpp"
#include "rapport/daemon/config.hpp"
#include "rapport/daemon/drivers.hpp"
#include "rapport/daemon/log.hpp"
#include "rapport/daemon/notify.hpp"
#include "rapport/daemon/people_setup.hpp"
#include "rapport/daemon/pipeline.hpp"
#include "rapport/daemon/status_json.hpp"
#include "rapport/daemon/status_server.hpp"
#include "rapport/hal/clock.hpp"
#include "rapport/realtime/rt_setup.hpp"

#ifndef RAPPORT_VERSION
#define RAPPORT_VERSION "0.0.0"
#endif

namespace {

using namespace rapport;
using namespace rapport::daemon;

constexpr const char* kDefaultConfig = "/etc/rapportd/rapportd.toml";

struct Cli {
  std::string config_path;
  bool check_config = false;
  std::string source, scenario, status_socket, record, log_level;
  std::vector<std::string> faults;
  std::int64_t frames = -1;
  bool fast = false;
  bool wait_for_client = false;
};

// Loads the file (or the built-in defaults) and applies the command line.
Result<Config> build_config(const Cli& cli) {
  std::string path = cli.config_path;
  if (path.empty() && std::filesystem::exists(kDefaultConfig)) path = kDefaultConfig;
  Result<Config> loaded = path.empty() ? Result<Config>(Config{}) : load_config(path);
  if (!loaded) return loaded;
  Config c = std::move(loaded.value());
  if (!cli.source.empty())
    if (auto s = apply_source_override(c, cli.source); !s) return Result<Config>(s);
  if (!cli.scenario.empty())
    if (auto s = apply_source_override(c, "synthetic:" + cli.scenario); !s) return Result<Config>(s);
  if (cli.fast) apply_fast(c);
  if (!cli.status_socket.empty()) c.status.socket = cli.status_socket;
  if (!cli.record.empty()) c.record.dir = cli.record;
  if (cli.frames >= 0) c.max_frames = cli.frames;
  for (const auto& f : cli.faults)
    if (auto s = apply_fault(c, f); !s) return Result<Config>(s);
  if (!cli.log_level.empty()) {
    const char* names[] = {"error", "warning", "notice", "info", "debug"};
    bool found = false;
    for (int i = 0; i < 5; ++i)
      if (cli.log_level == names[i]) {
        c.log_level = static_cast<LogLevel>(i + 3);
        found = true;
      }
    if (!found) return Result<Config>::error("--log-level: must be error, warning, notice, info or debug");
  }
  if (auto s = validate(c); !s) return Result<Config>::error(c.origin + ": " + s.message());
  return c;
}

std::string status_line(const Pipeline& p, double fps) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.1f fps, %" PRIu64 " frames, %" PRIu64 " deadline misses, source %s", fps,
                p.processed(), p.deadline_misses(), hal::to_string(p.source_state()));
  return buf;
}

void reload(const Cli& cli, Config& current) {
  notify::reloading();
  auto next = build_config(cli);
  if (!next) {
    LOG_ERROR("SIGHUP: keeping the running configuration: %s", next.message().c_str());
  } else {
    log::set_level(next->log_level);
    LOG_NOTICE("SIGHUP: reloaded %s (log level %s); source, pipeline, realtime and status "
               "settings take effect at the next restart",
               next->origin.c_str(), to_string(next->log_level));
    current.log_level = next->log_level;
  }
}

int run(const Cli& cli) {
  auto cfg = build_config(cli);
  if (!cfg) {
    LOG_ERROR("%s", cfg.message().c_str());
    return EX_CONFIG;
  }
  Config config = std::move(cfg.value());
  log::set_level(config.log_level);

  // Everything start-up reads is read and checked before anything starts, so
  // --check-config finds what start-up would, and both exit EX_CONFIG.
  const auto config_error = [&config](const std::string& message) {
    LOG_ERROR("%s", locate_config_error(config, message).c_str());
    return EX_CONFIG;
  };
  auto source = make_source(config);
  if (!source) return config_error(source.message());
  auto link = make_link(config);
  if (!link) return config_error(link.message());
  if (auto s = source_table().validate(config.source); !s) return config_error(s.message());
  if (auto s = link_table().validate(config.link); !s) return config_error(s.message());
  if (auto s = check_people_files(config.detection, config.tracking.enabled, config.cues); !s)
    return config_error(s.message());
  if (auto s = check_socket_path(resolve_socket_path(config)); !s)
    return config_error("[status] socket: " + s.message());
  if (cli.check_config) {
    std::printf("%s: configuration OK (source %s, link %s)\n", config.origin.c_str(), config.source.kind.c_str(),
                config.link.kind.c_str());
    // Every file start-up reads, so an operator sees which copy is used.
    if (config.origin.front() != '<') std::printf("  reads %s\n", config.origin.c_str());
    for (const std::string& f : source_table().files(config.source)) std::printf("  reads %s\n", f.c_str());
    for (const std::string& f : people_files(config.detection, config.tracking.enabled, config.cues))
      std::printf("  reads %s\n", f.c_str());
    return 0;
  }

  // Every thread inherits this mask; only the main thread takes signals.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  if (config.realtime.lock_memory)
    if (auto s = realtime::lock_memory(); !s)
      LOG_WARN("memory not locked, page faults may stall frames: %s", s.message().c_str());

  // Beside the pipeline, which feeds it through offer(); kind "none" has no
  // link and so no thread.
  std::optional<LinkThread> link_thread;
  if (link.value()) link_thread.emplace(std::move(link.value()), config.link.retry_s);
  Pipeline pipeline(config, std::move(source.value()));
  pipeline.set_link(link_thread ? &*link_thread : nullptr);
  // --wait-for-client: set on the status thread when a client's request first
  // reads the snapshot (?STATUS, ?PEOPLE, ?DETECTIONS). Requests are served in
  // order, so a client that sent ?WATCH first is watching by then.
  std::atomic<bool> client_asked{false};
  StatusServerOptions so;
  so.socket_path = resolve_socket_path(config);
  so.mode = config.status.mode;
  so.max_clients = config.status.max_clients;
  so.idle_timeout_s = config.status.idle_timeout_s;
  so.release = RAPPORT_VERSION;
  so.log_notice = [](const std::string& line) { LOG_NOTICE("%s", line.c_str()); };
  so.log_warning = [](const std::string& line) { LOG_WARN("%s", line.c_str()); };
  so.fuzzy_dir = config.detection.fuzzy_dir;
  so.activity_port = link_thread ? &*link_thread : nullptr;
  so.set_moving = [&pipeline](bool m) { pipeline.set_moving(m); };
  so.moving = [&pipeline] { return pipeline.moving(); };
  StatusServer server(
      so,
      [&pipeline, &client_asked](StatusSnapshot& s) {
        pipeline.read_snapshot(s);
        client_asked.store(true, std::memory_order_release);
      },
      [&pipeline](FrameReport& r) {
        if (!pipeline.pop_report(r)) return false;
        // Logged here, on the status thread: the pipeline thread does no I/O.
        if (r.detection.faces_count > 0 && log::enabled(LogLevel::Debug))
          LOG_DEBUG("detection: %s", detection_log_line(r.sequence, r.detection).c_str());
        return true;
      });
  if (auto s = server.open(); !s) {
    LOG_ERROR("status socket: %s", s.message().c_str());
    return EX_UNAVAILABLE;
  }
  std::atomic<bool> status_stop{false};
  std::thread status_thread;
  const auto start_status = [&] {
    status_thread = std::thread([&] {
      (void)realtime::set_thread_name("rapport-status");
      server.run(status_stop);
    });
  };
  const auto stop_status = [&] {
    status_stop.store(true, std::memory_order_relaxed);
    if (status_thread.joinable()) status_thread.join();
  };
  if (cli.wait_for_client) {
    // A test client sees every frame and the final state: the first frame is
    // processed only after its first snapshot request, and the run ends only
    // once it has disconnected (below). SIGHUP is ignored while waiting.
    start_status();
    LOG_INFO("--wait-for-client: waiting for a status client's ?STATUS, ?PEOPLE or ?DETECTIONS");
    while (!client_asked.load(std::memory_order_acquire)) {
      timespec timeout{0, 10'000'000};
      const int sig = sigtimedwait(&signals, nullptr, &timeout);
      if (sig == SIGTERM || sig == SIGINT) {
        stop_status();
        return 0;
      }
    }
  }
  if (auto s = pipeline.start(); !s) {
    LOG_ERROR("%s", s.message().c_str());
    stop_status();
    return EX_UNAVAILABLE;
  }
  if (link_thread) link_thread->start();
  if (!status_thread.joinable()) start_status();
  LOG_INFO("rapportd %s: source %s, link %s, status socket %s", RAPPORT_VERSION, config.source.kind.c_str(),
           config.link.kind.c_str(), server.socket_path().c_str());

  const auto wd_usec = notify::watchdog_usec();
  const std::int64_t wd_period_ns = wd_usec ? static_cast<std::int64_t>(*wd_usec) * 1000 / 2 : 0;
  if (wd_usec) LOG_INFO("watchdog: pinging every %.0f ms while the pipeline progresses", wd_period_ns / 1e6);
  std::int64_t next_ping = hal::mono_ns();
  std::uint64_t last_heartbeat = pipeline.heartbeat();
  bool ready = false;
  std::int64_t next_status = hal::mono_ns() + 5'000'000'000;
  std::uint64_t status_frames = 0;
  std::int64_t status_since = hal::mono_ns();
  double fps = 0.0;
  int exit_code = 0;
  bool lingering = false;

  for (;;) {
    std::int64_t wait_ns = 100'000'000;
    if (wd_period_ns) wait_ns = std::min(wait_ns, std::max<std::int64_t>(next_ping - hal::mono_ns(), 1'000'000));
    timespec timeout{0, static_cast<long>(wait_ns)};
    const int sig = sigtimedwait(&signals, nullptr, &timeout);
    if (sig == SIGTERM || sig == SIGINT) {
      LOG_INFO("%s: stopping", sig == SIGTERM ? "SIGTERM" : "SIGINT");
      break;
    }
    if (sig == SIGHUP) {
      reload(cli, config);
      notify::ready(status_line(pipeline, fps));
    }
    const std::int64_t now = hal::mono_ns();
    if (!ready && pipeline.processed() > 0) {
      ready = true;
      notify::ready(status_line(pipeline, fps));
      LOG_INFO("ready: first frame processed");
    }
    if (wd_period_ns && now >= next_ping) {
      const std::uint64_t hb = pipeline.heartbeat();
      // No progress, no ping: systemd then restarts a stalled daemon.
      if (hb != last_heartbeat) notify::watchdog();
      last_heartbeat = hb;
      next_ping = now + wd_period_ns;
    }
    if (now >= next_status) {
      const std::uint64_t n = pipeline.processed();
      fps = static_cast<double>(n - status_frames) * 1e9 / static_cast<double>(now - status_since);
      status_frames = n;
      status_since = now;
      notify::status(status_line(pipeline, fps));
      next_status = now + 5'000'000'000;
    }
    if (pipeline.finished()) {
      if (!cli.wait_for_client || server.clients() == 0) {
        if (pipeline.source_lost()) {
          // The camera thread logged why; a failed run must not look like a
          // finished one to a script or to systemd.
          LOG_ERROR("source %s failed and cannot be retried: stopping after %" PRIu64 " frames",
                    config.source.kind.c_str(), pipeline.processed());
          exit_code = EX_DATAERR;
        } else {
          LOG_INFO("processed %" PRIu64 " frames (--frames or end of stream): stopping", pipeline.processed());
        }
        break;
      }
      if (!lingering) LOG_INFO("--wait-for-client: last frame processed; serving until the clients disconnect");
      lingering = true;
    }
  }

  notify::stopping();
  pipeline.request_stop();
  status_stop.store(true, std::memory_order_relaxed);
  pipeline.join();
  // After the pipeline, its only producer: nothing is offered once it stops.
  if (link_thread) {
    link_thread->request_stop();
    link_thread->join();
    const LinkCounters lc = link_thread->counters();
    LOG_INFO("link %s: %" PRIu64 " frames offered, %" PRIu64 " published, %" PRIu64 " dropped, %" PRIu64 " errors",
             config.link.kind.c_str(), lc.offered, lc.published, lc.dropped, lc.errors);
  }
  stop_status();
  server.close();
  LOG_INFO("stopped after %" PRIu64 " frames, %" PRIu64 " deadline misses", pipeline.processed(),
           pipeline.deadline_misses());
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rapportd: sees who around the robot wants to interact"};
  Cli cli;
  app.add_option("-c,--config", cli.config_path,
                 std::string("TOML configuration (default ") + kDefaultConfig + " if present, else built-in defaults)");
  app.add_flag("--check-config", cli.check_config, "validate the configuration and exit");
  app.add_option("--source", cli.source,
                 "NAME[:ARG], NAME one of " + source_table().names() + "; e.g. synthetic:SCENARIO, replay:DIR");
  app.add_option("--scenario", cli.scenario, "synthetic world scenario (TOML)");
  app.add_option("--status-socket", cli.status_socket, "status socket path");
  app.add_option("--frames", cli.frames, "stop after N processed frames and exit 0")->check(CLI::NonNegativeNumber);
  app.add_flag("--fast", cli.fast, "synthetic and replay sources run as fast as possible");
  app.add_option("--record", cli.record, "record every captured frame into DIR");
  app.add_option("--log-level", cli.log_level, "error | warning | notice | info | debug");
  app.add_flag("--wait-for-client", cli.wait_for_client,
               "test aid: start at a status client's first snapshot request, end when it disconnects");
  app.add_option("--fault", cli.faults, "test-only fault injection, e.g. stall-pipeline-after=N");
  app.set_version_flag("-V,--version", std::string("rapportd ") + RAPPORT_VERSION);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : EX_USAGE;
  }
  return run(cli);
}
