// rapport-robot: the robot controller's end of rapport's link, for an
// integrator to see what reaches the controller (as gpsmon or candump do):
// it prints the SCORES, HEARTBEAT, ACTIVITY_SUMMARY and ACK messages the
// daemon sends, and sends PING, ACTIVITY_START, ACTIVITY_STOP and MOTION.
//
//   rapport-robot --pty /tmp/robot-tty              # a pty pair; the daemon's [link.serial] device = /tmp/robot-tty
//   rapport-robot --serial /dev/ttyUSB0 [--baud 9600] [--json]
//   rapport-robot --can can0 [--base-id 0x300] activity start greeting
//   rapport-robot --serial /dev/ttyUSB0 motion start  # the robot turns: rapportd detects on the near field
//
// Without a command it watches until Ctrl-C (or --frames / --duration), and
// takes commands typed on stdin, one per line. With one it sends it, prints
// the answer (and a stop's summary) and exits: 0 done, 1 refused or busy,
// 2 no answer within --timeout.
#include <fcntl.h>
#include <linux/can.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "controller.hpp"
#include "rapport/drivers/link/can/can_link.hpp"
#include "rapport/drivers/link/serial/serial_link.hpp"
#include "render.hpp"

namespace {

using namespace rapport;
using namespace rapport::robot;
using Clock = std::chrono::steady_clock;

constexpr int kExitRefused = 1, kExitNoAnswer = 2, kExitUsage = 64, kExitUnavailable = 69;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

int fail(int code, const std::string& msg) {
  std::fprintf(stderr, "rapport-robot: %s\n", msg.c_str());
  return code;
}

// The controller's side of a pseudo-terminal pair: the master here, the
// slave's name behind a symlink for the daemon's [link.serial] device. The
// slave is kept open (raw) too, so the line stays up while the daemon
// closes and reopens it.
struct PtyPair {
  int master = -1, slave = -1;
  std::string link;
  ~PtyPair() {
    if (!link.empty()) {
      std::error_code ec;
      std::filesystem::remove(link, ec);
    }
    if (slave >= 0) ::close(slave);
    if (master >= 0) ::close(master);
  }
};

Status open_pty(PtyPair& p, const std::string& link) {
  p.master = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (p.master < 0 || grantpt(p.master) != 0 || unlockpt(p.master) != 0) return Status::error("posix_openpt failed");
  char name[64] = {};
  if (ptsname_r(p.master, name, sizeof name) != 0) return Status::error("ptsname failed");
  p.slave = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  termios t{};
  if (p.slave < 0 || tcgetattr(p.slave, &t) != 0) return Status::error(std::string(name) + ": cannot open");
  cfmakeraw(&t);
  (void)tcsetattr(p.slave, TCSANOW, &t);
  std::error_code ec;
  if (std::filesystem::is_symlink(link, ec)) std::filesystem::remove(link, ec);
  std::filesystem::create_symlink(name, link, ec);
  if (ec) return Status::error(link + ": " + ec.message());
  p.link = link;
  std::fprintf(stderr, "rapport-robot: pty %s -> %s (set [link.serial] device = \"%s\")\n", link.c_str(), name,
               link.c_str());
  return Status::ok();
}

std::vector<std::string> words_of(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

struct Session {
  bool can = false;
  int fd = -1;
  std::uint32_t base_id = drivers::link::kCanDefaultBaseId;
  bool json = false;
  SerialReceiver serial;
  CanReceiver can_rx{drivers::link::kCanDefaultBaseId};

  void print(const Message& m) const {
    const std::string line = json ? to_json(m).dump() : to_text(m);
    std::fprintf(stdout, "%s\n", line.c_str());
    std::fflush(stdout);
  }

  Status send(const link::Request& r) const {
    if (can) {
      auto f = can_request_frame(r, base_id);
      if (!f) return f.status();
      if (::write(fd, &f.value(), sizeof(can_frame)) != static_cast<ssize_t>(sizeof(can_frame)))
        return Status::error("CAN write failed");
      return Status::ok();
    }
    const auto bytes = serial_frame(r);
    if (::write(fd, bytes.data(), bytes.size()) != static_cast<ssize_t>(bytes.size()))
      return Status::error("serial write failed");
    return Status::ok();
  }

  // Reads what is there; false when the device went away.
  bool read(const MessageSink& sink) {
    if (can) {
      can_frame f{};
      for (;;) {
        const ssize_t n = ::recv(fd, &f, sizeof f, MSG_DONTWAIT);
        if (n == static_cast<ssize_t>(sizeof f)) {
          can_rx.feed(f, sink);
          continue;
        }
        return n < 0 ? (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) : n != 0;
      }
    }
    std::uint8_t buf[512];
    for (;;) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) {
        serial.feed({buf, static_cast<std::size_t>(n)}, sink);
        continue;
      }
      // A pty master reads EIO while no one holds the slave: not gone.
      return n < 0 ? (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR || errno == EIO) : true;
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rapport-robot: the robot controller's end of rapport's link (drivers/link/PROTOCOL.md)"};
  std::string serial_dev, pty_link, can_if, parity = "none", base = "0x300";
  int baud = 9600;
  bool json = false;
  unsigned frames = 0;
  double duration_s = 0, timeout_s = 3;
  std::vector<std::string> command;
  auto* src = app.add_option_group("link", "where the robot is");
  src->add_option("--serial", serial_dev, "serial device the robot's link is on");
  src->add_option("--pty", pty_link, "create a pty pair and put its slave's name at this path, for the daemon");
  src->add_option("--can", can_if, "SocketCAN interface");
  src->require_option(1);
  app.add_option("--baud", baud, "serial line rate")->capture_default_str();
  app.add_option("--parity", parity, "serial parity: none, even, odd")->capture_default_str();
  app.add_option("--base-id", base, "the daemon's [link.can] base_id")->capture_default_str();
  app.add_flag("--json", json, "one JSON object per message (class SCORES, HEARTBEAT, ACTIVITY_SUMMARY, ACK)");
  app.add_option("--frames", frames, "watch: stop after this many SCORES");
  app.add_option("--duration", duration_s, "watch: stop after this many seconds");
  app.add_option("--timeout", timeout_s, "a command: how long to wait for the answer, s")->capture_default_str();
  app.add_option("command", command,
                 "ping | activity start NAME|NUMBER | activity stop | motion start|stop (none: watch)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  Session s;
  s.json = json;
  PtyPair pty;
  int own_fd = -1;
  if (!can_if.empty()) {
    drivers::link::CanOptions o;
    o.interface = can_if;
    try {
      o.base_id = static_cast<std::uint32_t>(std::stoul(base, nullptr, 0));
    } catch (const std::exception&) {
      return fail(kExitUsage, "--base-id " + base + ": not a number");
    }
    auto fd = drivers::link::open_socketcan_controller_side(o);
    if (!fd) return fail(kExitUnavailable, fd.message());
    own_fd = s.fd = fd.value();
    s.can = true;
    s.base_id = o.base_id;
    s.can_rx = CanReceiver(o.base_id);
  } else if (!pty_link.empty()) {
    if (Status st = open_pty(pty, pty_link); !st) return fail(kExitUnavailable, st.message());
    s.fd = pty.master;
  } else {
    drivers::link::SerialOptions o;
    o.device = serial_dev;
    o.baud = baud;
    if (!drivers::link::serial_baud_supported(baud)) return fail(kExitUsage, "--baud " + std::to_string(baud));
    if (parity == "even") o.parity = drivers::link::SerialOptions::Parity::Even;
    else if (parity == "odd") o.parity = drivers::link::SerialOptions::Parity::Odd;
    else if (parity != "none") return fail(kExitUsage, "--parity " + parity + ": none, even or odd");
    auto fd = drivers::link::open_raw_tty(o);
    if (!fd) return fail(kExitUnavailable, fd.message());
    own_fd = s.fd = fd.value();
  }

  // A command: send it, wait for its ACK (and a stop's summary).
  std::uint8_t next_tag = 1;
  bool waiting = false, want_summary = false;
  link::Request pending;
  int exit_code = 0;
  if (!command.empty()) {
    auto r = parse_request(command, next_tag++);
    if (!r) return fail(kExitUsage, r.message());
    pending = r.value();
    if (Status st = s.send(pending); !st) return fail(kExitUnavailable, st.message());
    waiting = true;
  }
  const auto started = Clock::now();
  const auto deadline = [&] {
    const double limit = waiting || want_summary ? timeout_s : duration_s;
    return limit > 0 && Clock::now() - started >= std::chrono::duration<double>(limit);
  };
  unsigned scores = 0;
  bool stdin_open = command.empty();
  std::string typed;
  const MessageSink sink = [&](const Message& m) {
    if (m.command == link::Command::Scores) ++scores;
    if (command.empty()) {
      s.print(m);
      return;
    }
    if (m.command == link::Command::Ack && m.ack.tag == pending.tag && m.ack.command == pending.command) {
      s.print(m);
      waiting = false;
      if (m.ack.result != link::AckResult::Ok) exit_code = kExitRefused;
      want_summary = m.ack.result == link::AckResult::Ok && pending.command == link::Command::ActivityStop;
    } else if (m.command == link::Command::ActivitySummary && want_summary) {
      s.print(m);
      want_summary = false;
    }
  };
  while (!g_stop) {
    if (!command.empty() && !waiting && !want_summary) break;
    if (command.empty() && frames > 0 && scores >= frames) break;
    if (deadline()) {
      if (waiting || want_summary) exit_code = kExitNoAnswer;
      if (waiting || want_summary)
        std::fprintf(stderr, "rapport-robot: no %s within %.1f s\n", waiting ? "ACK" : "ACTIVITY_SUMMARY", timeout_s);
      break;
    }
    pollfd p[2] = {{s.fd, POLLIN, 0}, {STDIN_FILENO, POLLIN, 0}};
    if (::poll(p, stdin_open ? 2 : 1, 100) < 0 && errno != EINTR) break;
    if ((p[0].revents & (POLLERR | POLLNVAL)) || ((p[0].revents & POLLHUP) && pty.master < 0))
      return fail(kExitUnavailable, "the link's device went away");
    if (p[0].revents & POLLIN)
      if (!s.read(sink)) return fail(kExitUnavailable, "the link's device went away");
    if (stdin_open && (p[1].revents & (POLLIN | POLLHUP))) {
      char buf[256];
      const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
      if (n <= 0) {
        stdin_open = false;
        continue;
      }
      typed.append(buf, static_cast<std::size_t>(n));
      for (std::size_t nl; (nl = typed.find('\n')) != std::string::npos; typed.erase(0, nl + 1)) {
        const auto w = words_of(typed.substr(0, nl));
        if (w.empty()) continue;
        auto r = parse_request(w, next_tag++);
        if (!r) {
          std::fprintf(stderr, "rapport-robot: %s\n", r.message().c_str());
          continue;
        }
        if (Status st = s.send(r.value()); !st) std::fprintf(stderr, "rapport-robot: %s\n", st.message().c_str());
      }
    }
  }
  if (s.can) s.can_rx.flush(sink);
  if (own_fd >= 0) ::close(own_fd);
  return exit_code;
}
