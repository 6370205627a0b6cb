// rapportctl: query a running rapportd over its status socket.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "client.hpp"
#include "rapport/daemon/protocol.hpp"
#include "render.hpp"

namespace {

namespace proto = rapport::protocol;
using ojson = nlohmann::ordered_json;
using rapportctl::Connection;

constexpr int kReplyTimeoutMs = 5000;
volatile std::sig_atomic_t g_interrupted = 0;
void on_signal(int) { g_interrupted = 1; }

int fail(const std::string& msg) {
  std::fprintf(stderr, "rapportctl: %s\n", msg.c_str());
  return 1;
}

void print(const std::string& s) {
  std::fwrite(s.data(), 1, s.size(), stdout);
  std::fflush(stdout);
}

// Connects and consumes the VERSION greeting.
bool open_session(Connection& c, const std::string& path, ojson& version, std::string& error) {
  if (!c.connect(path, error)) {
    error += " — is rapportd running?";
    return false;
  }
  std::string raw;
  switch (c.next(version, raw, kReplyTimeoutMs, error)) {
    case Connection::Read::Ok: break;
    case Connection::Read::Timeout: error = "no greeting from rapportd on " + path; return false;
    case Connection::Read::Closed: error = "rapportd closed the connection"; return false;
    case Connection::Read::Error: return false;
  }
  const std::string cls = version.value(proto::key::kClass, "");
  if (cls == proto::cls::kError) {
    error = "rapportd: " + version.value(proto::key::kMessage, std::string("error"));
    return false;
  }
  if (cls != proto::cls::kVersion) {
    error = "unexpected greeting: " + raw;
    return false;
  }
  const int major = version.value(proto::key::kProtoMajorKey, 0);
  if (major != proto::kProtoMajor)
    std::fprintf(stderr, "rapportctl: warning: protocol %d.x, this client speaks %d.x\n", major, proto::kProtoMajor);
  return true;
}

// Sends one request and waits for the object of class `want` (or ERROR).
int request(const std::string& path, const std::string& req, std::string_view want, bool json,
            std::string (*render)(const ojson&)) {
  Connection c;
  ojson j;
  std::string raw, error;
  if (!open_session(c, path, j, error)) return fail(error);
  if (!c.send(req, error)) return fail(error);
  for (;;) {
    switch (c.next(j, raw, kReplyTimeoutMs, error)) {
      case Connection::Read::Ok: break;
      case Connection::Read::Timeout: return fail("no reply from rapportd to " + req);
      case Connection::Read::Closed: return fail("rapportd closed the connection");
      case Connection::Read::Error: return fail(error);
    }
    const std::string cls = j.value(proto::key::kClass, "");
    if (cls == proto::cls::kError) return fail("rapportd: " + j.value(proto::key::kMessage, std::string("error")));
    if (cls != want) continue;  // e.g. a FRAME if something else enabled watching
    print(json ? raw + "\n" : render(j));
    return 0;
  }
}

std::string render_people_reply(const ojson& j) {
  return "sequence " + std::to_string(j.value("sequence", 0ULL)) + "\n" +
         rapportctl::render_people(j.contains("people") ? j["people"] : ojson::array());
}

// Redraws in place without flicker: home the cursor, overwrite each line and
// clear its tail, then clear whatever is left below from a longer screen.
std::string redraw(const std::string& screen) {
  std::string o = "\x1b[H";
  for (char ch : screen) {
    if (ch == '\n') o += "\x1b[K";
    o += ch;
  }
  return o + "\x1b[J";
}

struct WatchOptions {
  bool json = false;
  long long count = 0;      // exit after this many FRAMEs; 0: until Ctrl-C
  double max_hz = 0.0;      // passed to ?WATCH
  double interval_s = 1.0;  // ?STATUS period
};

int watch(const std::string& path, const WatchOptions& o) {
  Connection c;
  ojson j, status, frame;
  std::string raw, error;
  if (!open_session(c, path, j, error)) return fail(error);
  if (o.json) print(j.dump() + "\n");
  const bool tty = !o.json && ::isatty(STDOUT_FILENO) == 1;
  const ojson req = {{proto::key::kEnable, true}, {proto::key::kMaxHz, o.max_hz}};
  const std::string status_req = proto::make_request(proto::cls::kStatus);
  if (!c.send(proto::make_request(proto::cls::kWatch, req.dump()) + status_req, error)) return fail(error);

  using clock = std::chrono::steady_clock;
  const auto period = std::chrono::milliseconds(static_cast<long long>(o.interval_s * 1000.0));
  auto next_status = clock::now() + period;
  unsigned long long frames = 0;
  bool first_draw = true;
  while (g_interrupted == 0) {
    // Checked before reading, so a flood of FRAMEs cannot starve the refresh.
    if (clock::now() >= next_status) {
      if (!c.send(status_req, error)) return fail(error);
      next_status = clock::now() + period;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(next_status - clock::now()).count();
    const auto r = c.next(j, raw, left > 0 ? static_cast<int>(left) : 0, error);
    if (r == Connection::Read::Closed) return fail("rapportd closed the connection");
    if (r == Connection::Read::Error) return fail(error);
    if (r == Connection::Read::Timeout) continue;  // time for STATUS, or Ctrl-C
    const std::string cls = j.value(proto::key::kClass, "");
    if (cls == proto::cls::kError) return fail("rapportd: " + j.value(proto::key::kMessage, std::string("error")));
    if (o.json) {
      print(raw + "\n");
    } else if (cls == proto::cls::kFrame || cls == proto::cls::kStatus) {
      (cls == proto::cls::kFrame ? frame : status) = j;
      if (cls == proto::cls::kFrame) ++frames;
      if (tty) {
        print((first_draw ? "\x1b[2J" : "") + redraw(rapportctl::render_watch(path, status, frame, frames)));
        first_draw = false;
      } else {
        print(cls == proto::cls::kFrame ? rapportctl::frame_line(j) : rapportctl::status_line(j));
      }
    }
    if (o.json && cls == proto::cls::kFrame) ++frames;
    if (o.count > 0 && frames >= static_cast<unsigned long long>(o.count)) break;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Query a running rapportd over its status socket (see daemon/PROTOCOL.md)."};
  app.require_subcommand(1);
  std::string socket = rapportctl::default_socket_path();
  app.add_option("-s,--socket", socket,
                 "Status socket (default: $RAPPORT_STATUS_SOCKET, else /run/rapportd/status.sock)");

  bool status_json = false, people_json = false, version_json = false, detections_json = false;
  auto* status = app.add_subcommand("status", "Pipeline health: frames, timings, stages, clients");
  status->add_flag("--json", status_json, "Print the raw STATUS object");
  auto* people = app.add_subcommand("people", "The people being tracked now");
  people->add_flag("--json", people_json, "Print the raw PEOPLE object");
  auto* detections = app.add_subcommand("detections", "Faces found in the last frame and the FST1/FST2 verdicts");
  detections->add_flag("--json", detections_json, "Print the raw DETECTIONS object");
  auto* version = app.add_subcommand("version", "Client and daemon versions");
  version->add_flag("--json", version_json, "Print the raw VERSION object");
  bool activity_json = false;
  std::string activity_name;
  auto* activity = app.add_subcommand("activity", "The running or last activity and each person's GHR");
  activity->add_flag("--json", activity_json, "Print the raw ACTIVITY object");
  auto* activity_start = activity->add_subcommand("start", "Start an activity: GHR sums from now");
  activity_start->add_option("name", activity_name, "Its name, 1-32 printable characters")->required();
  auto* activity_stop = activity->add_subcommand("stop", "Stop it: its summary is printed and logged");
  activity_start->fallthrough();  // --json after start or stop is activity's
  activity_stop->fallthrough();
  bool motion_json = false;
  auto* motion = app.add_subcommand("motion", "Whether the robot moves, as the detector is told (?MOTION)");
  motion->add_flag("--json", motion_json, "Print the raw MOTION object");
  auto* motion_start = motion->add_subcommand("start", "The robot turns or drives: detect on the near field");
  auto* motion_stop = motion->add_subcommand("stop", "It stopped: relearn the background");
  motion_start->fallthrough();
  motion_stop->fallthrough();
  bool explain_json = false;
  long long explain_id = 0;
  auto* explain = app.add_subcommand("explain", "Why a person's scores are what they are: each fuzzy system's rules");
  explain->add_option("id", explain_id, "The person's id (rapportctl people)")->required();
  explain->add_flag("--json", explain_json, "Print the raw EXPLAIN object");
  WatchOptions wo;
  auto* watch_cmd = app.add_subcommand("watch", "Live view, one update per frame, until Ctrl-C");
  watch_cmd->add_flag("--json", wo.json, "Print the raw objects, one per line");
  watch_cmd->add_option("-n,--count", wo.count, "Exit after N frames")->check(CLI::NonNegativeNumber);
  watch_cmd->add_option("--max-hz", wo.max_hz, "Ask for at most this many FRAME updates per second (0: all)")
      ->check(CLI::NonNegativeNumber);
  watch_cmd->add_option("--interval", wo.interval_s, "Seconds between STATUS refreshes")->check(CLI::PositiveNumber);

  CLI11_PARSE(app, argc, argv);

  struct sigaction sa {};
  sa.sa_handler = on_signal;  // no SA_RESTART: poll() returns EINTR and watch exits cleanly
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  if (*status)
    return request(socket, proto::make_request(proto::cls::kStatus), proto::cls::kStatus, status_json,
                   rapportctl::render_status);
  if (*people)
    return request(socket, proto::make_request(proto::cls::kPeople), proto::cls::kPeople, people_json,
                   render_people_reply);
  if (*detections)
    return request(socket, proto::make_request(proto::cls::kDetections), proto::cls::kDetections, detections_json,
                   rapportctl::render_detections);
  if (*explain)
    return request(socket, proto::make_request(proto::cls::kExplain, ojson({{"id", explain_id}}).dump()),
                   proto::cls::kExplain, explain_json, rapportctl::render_explain);
  if (*activity) {
    std::string args;
    if (*activity_start) args = ojson({{"start", activity_name}}).dump();
    if (*activity_stop) args = R"({"stop":true})";
    return request(socket, proto::make_request(proto::cls::kActivity, args), proto::cls::kActivity, activity_json,
                   rapportctl::render_activity);
  }
  if (*motion) {
    std::string args;
    if (*motion_start) args = R"({"moving":true})";
    if (*motion_stop) args = R"({"moving":false})";
    return request(socket, proto::make_request(proto::cls::kMotion, args), proto::cls::kMotion, motion_json,
                   rapportctl::render_motion);
  }
  if (*watch_cmd) return watch(socket, wo);
  // version
  Connection c;
  ojson v;
  std::string error;
  if (!open_session(c, socket, v, error)) return fail(error);
  if (version_json) {
    print(v.dump() + "\n");
  } else {
    print(std::string("rapportctl ") + RAPPORTCTL_VERSION + "\nrapportd " +
          v.value(proto::key::kRelease, std::string("?")) + " (protocol " +
          std::to_string(v.value(proto::key::kProtoMajorKey, 0)) + "." +
          std::to_string(v.value(proto::key::kProtoMinorKey, 0)) + ")\n");
  }
  return 0;
}
