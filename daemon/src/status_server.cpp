#include "rapport/daemon/status_server.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string_view>
#include <utility>
#include <vector>

#include "activity_request.hpp"
#include "explain_request.hpp"
#include "rapport/daemon/status_json.hpp"
#include "rapport/hal/stereo_frame.hpp"
#include "status_socket.hpp"

namespace rapport::daemon {
namespace {

// A request longer than this without a terminator is an error and discarded.
constexpr std::size_t kMaxRequestBytes = 4096;
// Unparsed input held per client: one maximal request plus room to spare;
// beyond it we stop reading (the kernel buffer then pushes back on the client).
constexpr std::size_t kInputCap = 2 * kMaxRequestBytes;
constexpr std::size_t kMinClientBuffer = 8 * 1024;
// Reports drained per loop iteration at most, so requests are served even if
// the pipeline somehow outruns us.
constexpr int kMaxDrainPerIteration = 1024;

std::string_view trim(std::string_view s) {
  const auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && ws(s.front())) s.remove_prefix(1);
  while (!s.empty() && ws(s.back())) s.remove_suffix(1);
  return s;
}

// Error messages quote the offending request, shortened.
std::string quote(std::string_view req) {
  constexpr std::size_t kMax = 64;
  return req.size() <= kMax ? std::string(req) : std::string(req.substr(0, kMax)) + "...";
}

struct Client {
  int fd = -1;
  std::string in;   // bytes not yet parsed into requests
  std::string out;  // bytes not yet sent start at out_off
  std::size_t out_off = 0;
  bool discarding = false;      // skipping an over-long request up to its terminator
  bool eof = false;             // peer shut down its write side: flush, then close
  bool eof_terminated = false;  // a final newline was added to `in` after EOF
  bool dead = false;
  bool watch = false;
  double max_hz = 0.0;  // 0: every frame
  bool rate_armed = false;
  std::int64_t next_due_ns = 0;
  std::int64_t last_sent_ns = 0;
  std::uint64_t dropped = 0;

  std::size_t pending() const { return out.size() - out_off; }
  void compact() {
    if (out_off == out.size()) {
      out.clear();
      out_off = 0;
    } else if (out_off > out.size() / 2) {
      out.erase(0, out_off);
      out_off = 0;
    }
  }
};

}  // namespace

struct StatusServer::Impl {
  StatusServerOptions opts;
  std::function<void(StatusSnapshot&)> read_snapshot;
  std::function<bool(FrameReport&)> pop_report;

  ListenSocket sock;

  std::size_t buffer_limit = 0;  // per-client output bound
  std::size_t update_limit = 0;  // FRAME updates may fill only up to here, the rest is kept for replies

  std::vector<Client> conns;
  std::vector<pollfd> pfds;
  StatusSnapshot snapshot{};
  bool snapshot_fresh = false;  // read at most once per loop iteration
  FrameReport report{};
  // ?ACTIVITY's: every drained report is added while one runs, so it sees
  // every frame the pipeline reported, watched or not.
  perception::scores::Activity activity;
  std::uint16_t activity_number = hal::kActivityByName;  // as the controller started it
  Explainer explainer;
  std::uint64_t last_sequence = 0;
  std::int64_t last_wall_ns = 0;
  std::string frame_line;
  std::string scratch;

  // Written by the status thread only; read from anywhere (hence relaxed atomics:
  // they are counters, nothing is published through them).
  std::atomic<std::uint64_t> dropped_total{0};
  std::atomic<int> connected{0};

  const StatusSnapshot& latest() {
    if (!snapshot_fresh) {
      read_snapshot(snapshot);
      snapshot_fresh = true;
    }
    return snapshot;
  }

  // Replies to requests: kept unless even the whole buffer cannot hold them,
  // in which case the client is hopelessly behind and is disconnected.
  void queue_reply(Client& c, const nlohmann::ordered_json& j) {
    scratch.clear();
    append_line(scratch, j);
    if (c.pending() + scratch.size() > buffer_limit) {
      c.dead = true;
      return;
    }
    c.compact();
    c.out += scratch;
  }

  bool queue_update(Client& c, const std::string& line) {
    if (c.pending() + line.size() > update_limit) {
      ++c.dropped;
      dropped_total.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    c.compact();
    c.out += line;
    return true;
  }

  void flush(Client& c) {
    while (!c.dead && c.pending() > 0) {
      const ssize_t n = ::send(c.fd, c.out.data() + c.out_off, c.pending(), MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n > 0) {
        c.out_off += static_cast<std::size_t>(n);
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        break;
      } else {
        c.dead = true;  // EPIPE, ECONNRESET: the peer is gone
      }
    }
    c.compact();
  }

  void handle_watch(Client& c, std::string_view args) {
    if (!args.empty()) {
      const auto j = nlohmann::json::parse(args, nullptr, false);
      if (j.is_discarded() || !j.is_object()) {
        queue_reply(c, error_json("?WATCH expects a JSON object: " + quote(args)));
        return;
      }
      bool enable = true;  // gpsd: a WATCH object enables unless told otherwise
      double hz = c.max_hz;
      if (const auto it = j.find(protocol::key::kEnable); it != j.end()) {
        if (!it->is_boolean()) {
          queue_reply(c, error_json("?WATCH: \"enable\" must be true or false"));
          return;
        }
        enable = it->get<bool>();
      }
      if (const auto it = j.find(protocol::key::kMaxHz); it != j.end()) {
        if (!it->is_number() || !std::isfinite(it->get<double>()) || it->get<double>() < 0.0) {
          queue_reply(c, error_json("?WATCH: \"max_hz\" must be a number >= 0 (0: every frame)"));
          return;
        }
        hz = it->get<double>();
      }
      if (enable && (!c.watch || hz != c.max_hz)) c.rate_armed = false;  // next frame goes out
      c.watch = enable;
      c.max_hz = hz;
    }
    queue_reply(c, watch_json(c.watch, c.max_hz));
  }

  void handle_request(Client& c, std::string_view req) {
    if (req.size() < 2 || req.front() != '?') {
      queue_reply(c, error_json("expected ?NAME; or ?NAME=JSON; got: " + quote(req)));
      return;
    }
    std::size_t i = 1;
    while (i < req.size() && ((req[i] >= 'A' && req[i] <= 'Z') || (req[i] >= '0' && req[i] <= '9') || req[i] == '_'))
      ++i;
    const std::string_view name = req.substr(1, i - 1);
    std::string_view args;
    if (i < req.size()) {
      if (req[i] != '=') {
        queue_reply(c, error_json("malformed request: " + quote(req)));
        return;
      }
      args = trim(req.substr(i + 1));
    }
    namespace cls = protocol::cls;
    if (name == cls::kWatch) return handle_watch(c, args);
    if (name == cls::kExplain) {
      queue_reply(c, explainer.serve(args, latest()));
      return;
    }
    if (name == cls::kActivity) {
      const bool was_running = activity.running();
      queue_reply(c, serve_activity(activity, args, last_sequence, last_wall_ns, opts.log_notice));
      if (!was_running && activity.running()) activity_number = hal::kActivityByName;
      if (was_running && !activity.running()) send_summary();
      return;
    }
    if (name != cls::kVersion && name != cls::kStatus && name != cls::kPeople && name != cls::kDetections) {
      queue_reply(c, error_json("unknown request: " + quote(req)));
      return;
    }
    if (!args.empty() && nlohmann::json::parse(args, nullptr, false).is_discarded()) {
      queue_reply(c, error_json("malformed JSON in request: " + quote(req)));
      return;
    }
    if (name == cls::kVersion) {
      queue_reply(c, version_json(opts.release));
    } else if (name == cls::kStatus) {
      const ClientCounters counters{static_cast<int>(conns.size()), dropped_total.load(std::memory_order_relaxed)};
      queue_reply(c, status_json(latest(), hal::now().mono_ns, counters));
    } else if (name == cls::kDetections) {
      queue_reply(c, detections_json(latest()));
    } else {
      queue_reply(c, people_json(latest()));
    }
  }

  // Splits c.in into requests, each ended by ';' or a newline outside a JSON
  // string. Stops while the output buffer is past the update limit, so a
  // client pipelining requests without reading is slowed, not disconnected.
  void process_input(Client& c) {
    std::size_t start = 0;
    while (!c.dead && c.pending() <= update_limit) {
      if (c.discarding) {
        const auto end = c.in.find_first_of(";\n", start);
        if (end == std::string::npos) {
          start = c.in.size();
          break;
        }
        start = end + 1;
        c.discarding = false;
        continue;
      }
      bool in_string = false, escaped = false;
      std::size_t end = std::string::npos;
      for (std::size_t k = start; k < c.in.size(); ++k) {
        const char ch = c.in[k];
        if (in_string) {
          if (escaped) escaped = false;
          else if (ch == '\\') escaped = true;
          else if (ch == '"') in_string = false;
          if (ch == '\n') {  // a newline always ends a request, even inside a string
            end = k;
            break;
          }
        } else if (ch == '"') {
          in_string = true;
        } else if (ch == ';' || ch == '\n') {
          end = k;
          break;
        }
      }
      if (end == std::string::npos) {
        if (c.in.size() - start > kMaxRequestBytes) {
          queue_reply(c, error_json("request too long (more than " + std::to_string(kMaxRequestBytes) +
                                    " bytes without ';' or newline); discarded"));
          start = c.in.size();
          c.discarding = true;
        }
        break;
      }
      const std::string_view req = trim(std::string_view(c.in).substr(start, end - start));
      start = end + 1;
      if (req.size() > kMaxRequestBytes) {
        queue_reply(c, error_json("request too long (more than " + std::to_string(kMaxRequestBytes) + " bytes)"));
      } else if (!req.empty()) {
        handle_request(c, req);
      }
    }
    c.in.erase(0, start);
  }

  void read_from(Client& c) {
    char buf[4096];
    const std::size_t room = std::min(sizeof buf, kInputCap - std::min(kInputCap, c.in.size()));
    if (room == 0) return;
    const ssize_t n = ::recv(c.fd, buf, room, MSG_DONTWAIT);
    if (n > 0) {
      c.in.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0) {
      c.eof = true;
    } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      c.dead = true;
    }
  }

  void accept_clients() {
    for (;;) {
      const int fd = ::accept4(sock.fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) return;  // EAGAIN, or a transient error (EMFILE...): retry next poll
      if (static_cast<int>(conns.size()) >= opts.max_clients) {
        const std::string line = to_line(error_json("too many clients (max " + std::to_string(opts.max_clients) +
                                                    "); try again later"));
        (void)!::send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
        ::close(fd);
        continue;
      }
      Client c;
      c.fd = fd;
      queue_reply(c, version_json(opts.release));
      conns.push_back(std::move(c));
    }
  }

  // Rate limit on the frames' own clock (capture time), so the result does not
  // depend on when the status thread happens to drain the queue. A 1/8-interval
  // tolerance absorbs capture jitter (15 fps with max_hz 5 gives every 3rd frame).
  static bool due(Client& c, std::int64_t t) {
    if (c.max_hz <= 0.0) return true;
    // At least one frame an hour, whatever tiny max_hz was asked for.
    const auto interval = static_cast<std::int64_t>(std::min(1e9 / c.max_hz, 3600e9));
    if (!c.rate_armed || t < c.last_sent_ns) {
      c.rate_armed = true;
      c.next_due_ns = t + interval;
    } else if (t >= c.next_due_ns - interval / 8) {
      c.next_due_ns = (t - c.next_due_ns >= interval) ? t + interval
                                                      : std::max(c.next_due_ns + interval, t + interval / 2);
    } else {
      return false;
    }
    c.last_sent_ns = t;
    return true;
  }

  void dispatch_reports() {
    const bool any_watcher = std::any_of(conns.begin(), conns.end(),
                                         [](const Client& c) { return c.watch && !c.dead; });
    for (int n = 0; n < kMaxDrainPerIteration && pop_report(report); ++n) {
      last_sequence = report.sequence;
      last_wall_ns = report.capture_wall_ns;
      activity.add(report.people);
      if (!any_watcher) continue;
      frame_line.clear();
      append_line(frame_line, frame_json(report));
      const std::int64_t t = report.capture_wall_ns > 0 ? report.capture_wall_ns : hal::now().mono_ns;
      for (Client& c : conns) {
        if (!c.watch || c.dead || c.eof) continue;
        // A frame that is due but does not fit is dropped and counted; the
        // rate schedule still advances (the client missed that update).
        if (due(c, t)) queue_update(c, frame_line);
      }
    }
  }

  // After the frames drained this iteration, so a request acts on the
  // activity as of the latest frame, as ?ACTIVITY does.
  void serve_link_requests() {
    ActivityPort* port = opts.activity_port;
    if (!port) return;
    hal::ActivityRequest r;
    while (port->take_request(r)) {
      const hal::RequestResult result = serve_link_activity(activity, activity_number, r, last_sequence, last_wall_ns,
                                                            opts.log_notice);
      port->answer(r, result);
      if (result == hal::RequestResult::Done && r.kind == hal::ActivityRequest::Kind::Stop) send_summary();
    }
  }

  void send_summary() {
    if (opts.activity_port && !opts.activity_port->send_summary(summarise(activity, activity_number)) &&
        opts.log_notice)
      opts.log_notice("activity summary not sent to the robot link: its queue is full");
  }

  void close_client(Client& c) {
    if (c.fd >= 0) ::close(c.fd);
    c.fd = -1;
  }

  void serve_once(int timeout_ms) {
    pfds.clear();
    pfds.push_back({sock.fd, POLLIN, 0});
    for (const Client& c : conns) {
      short ev = 0;
      if (!c.eof && c.in.size() < kInputCap && c.pending() <= update_limit) ev |= POLLIN;
      if (c.pending() > 0) ev |= POLLOUT;
      pfds.push_back({c.fd, ev, 0});
    }
    const int rc = ::poll(pfds.data(), pfds.size(), timeout_ms);
    snapshot_fresh = false;
    const std::size_t polled = conns.size();
    if (rc > 0) {
      for (std::size_t i = 0; i < polled; ++i) {
        Client& c = conns[i];
        const short re = pfds[i + 1].revents;
        if (re & (POLLERR | POLLNVAL)) c.dead = true;
        if (!c.dead && (re & POLLIN)) read_from(c);
        if (!c.dead && (re & POLLHUP) && !(re & POLLIN)) c.dead = true;  // both directions closed
      }
      if (pfds[0].revents & POLLIN) accept_clients();
    }
    dispatch_reports();
    serve_link_requests();
    for (Client& c : conns) {
      if (c.dead) continue;
      process_input(c);
      flush(c);
      // After EOF, whatever is left in `in` is an unterminated last request:
      // serve it (like a final newline), then close once everything is sent.
      if (c.eof && !c.eof_terminated && !c.dead) {
        c.in += '\n';
        c.eof_terminated = true;
        process_input(c);
        flush(c);
      }
      if (c.eof && c.in.empty() && c.pending() == 0) c.dead = true;
    }
    for (Client& c : conns)
      if (c.dead) close_client(c);
    std::erase_if(conns, [](const Client& c) { return c.fd < 0; });
    connected.store(static_cast<int>(conns.size()), std::memory_order_relaxed);
  }
};

StatusServer::StatusServer(StatusServerOptions opts, std::function<void(StatusSnapshot&)> read_snapshot,
                           std::function<bool(FrameReport&)> pop_report)
    : impl_(std::make_unique<Impl>()) {
  impl_->opts = std::move(opts);
  impl_->read_snapshot = std::move(read_snapshot);
  impl_->pop_report = std::move(pop_report);
  impl_->buffer_limit = std::max(impl_->opts.client_buffer_bytes, kMinClientBuffer);
  // A quarter of the buffer (at least 4 KiB) stays free of FRAME updates for replies.
  impl_->update_limit = impl_->buffer_limit - std::max<std::size_t>(impl_->buffer_limit / 4, 4096);
  if (impl_->opts.max_clients < 1) impl_->opts.max_clients = 1;
}

StatusServer::~StatusServer() { close(); }

Status StatusServer::open() {
  Impl& m = *impl_;
  if (m.sock.fd >= 0) return Status::error("status socket already open");
  if (Status s = m.explainer.init(m.opts.fuzzy_dir); !s) return Status::error("?EXPLAIN: " + s.message());
  if (m.opts.socket_activation) {
    if (Status s = adopt_activated_socket(m.opts.socket_path, m.sock); !s) return s;
    if (m.sock.fd >= 0) return Status::ok();
  }
  return bind_socket_path(m.opts.socket_path, m.opts.mode, m.sock);
}

void StatusServer::run(const std::atomic<bool>& stop) {
  if (impl_->sock.fd < 0) return;
  // acquire: whoever sets stop may have prepared state we read afterwards.
  while (!stop.load(std::memory_order_acquire)) impl_->serve_once(impl_->opts.poll_timeout_ms);
}

void StatusServer::close() {
  Impl& m = *impl_;
  for (Client& c : m.conns) m.close_client(c);
  m.conns.clear();
  m.connected.store(0, std::memory_order_relaxed);
  close_listen_socket(m.sock, m.opts.socket_path);
}

std::uint64_t StatusServer::dropped_updates() const { return impl_->dropped_total.load(std::memory_order_relaxed); }
int StatusServer::clients() const { return impl_->connected.load(std::memory_order_relaxed); }
bool StatusServer::socket_activated() const { return impl_->sock.activated; }
const std::string& StatusServer::socket_path() const { return impl_->opts.socket_path; }

}  // namespace rapport::daemon
