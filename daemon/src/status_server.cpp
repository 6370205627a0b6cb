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
#include "motion_request.hpp"
#include "rapport/daemon/status_json.hpp"
#include "rapport/hal/clock.hpp"
#include "rapport/hal/stereo_frame.hpp"
#include "status_clients.hpp"
#include "status_request.hpp"
#include "status_socket.hpp"

namespace rapport::daemon {
namespace {

// Unparsed input held per client: one maximal request plus room to spare;
// beyond it we stop reading (the kernel buffer then pushes back on the client).
constexpr std::size_t kInputCap = 2 * kMaxRequestBytes;
constexpr std::size_t kMinClientBuffer = 8 * 1024;
// Reports drained per loop iteration at most, so requests are served even if
// the pipeline somehow outruns us.
constexpr int kMaxDrainPerIteration = 1024;
// How long the listening socket is left alone when no descriptor can be had
// even with the reserve given up (someone else took it meanwhile).
constexpr std::int64_t kAcceptPauseNs = 100'000'000;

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
  // Status thread only (STATUS.clients).
  std::uint64_t refused = 0, evicted = 0, idle_closed = 0, no_descriptor = 0;
  FdReserve reserve;
  std::int64_t accept_paused_until_ns = 0;
  std::int64_t now_ns = 0;  // this loop iteration's CLOCK_MONOTONIC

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
    Request parsed;
    std::string error;
    if (!parse_request(req, parsed, error)) {
      queue_reply(c, error_json(error));
      return;
    }
    const std::string_view name = parsed.name, args = parsed.args;
    namespace cls = protocol::cls;
    if (name == cls::kWatch) return handle_watch(c, args);
    if (name == cls::kExplain) {
      queue_reply(c, explainer.serve(args, latest()));
      return;
    }
    if (name == cls::kMotion) {
      queue_reply(c, serve_motion(opts, args, latest().detection.foreground));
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
      ClientCounters counters;
      counters.connected = static_cast<int>(conns.size());
      counters.max = opts.max_clients;
      counters.dropped_updates = dropped_total.load(std::memory_order_relaxed);
      counters.refused = refused;
      counters.evicted = evicted;
      counters.idle_closed = idle_closed;
      counters.no_descriptor = no_descriptor;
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
    std::string_view req;
    while (!c.dead && c.pending() <= update_limit) {
      const RequestScanner::Step step = c.scanner.next(c.in, start, req);
      if (step == RequestScanner::Step::NeedMore) break;
      if (step == RequestScanner::Step::TooLong)
        queue_reply(c, error_json("request too long (more than " + std::to_string(kMaxRequestBytes) +
                                  " bytes); discarded"));
      else if (!req.empty()) handle_request(c, req);
    }
    c.in.erase(0, start);
  }

  void read_from(Client& c) {
    char buf[4096];
    const std::size_t room = std::min(sizeof buf, kInputCap - std::min(kInputCap, c.in.size()));
    if (room == 0) return;
    const ssize_t n = ::recv(c.fd, buf, room, MSG_DONTWAIT);
    if (n > 0) {
      c.asked = true;
      c.in.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0) {
      c.eof = true;
    } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      c.dead = true;
    }
  }

  // Tells a connection why it is closed, best effort, and closes it.
  static void refuse(int fd, const std::string& why) {
    const std::string line = to_line(error_json(why));
    (void)!::send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    ::close(fd);
  }

  void close_with(Client& c, const std::string& why) {
    queue_reply(c, error_json(why));
    flush(c);
    c.dead = true;
  }

  // The idle client to replace in the given kind of slot. Its request may be
  // in the socket unread (it connected this iteration), so look before
  // taking it for idle.
  Client* idle_victim(bool reserved_slot) {
    for (;;) {
      const std::ptrdiff_t best = oldest_idle(conns, reserved_slot);
      if (best < 0) return nullptr;
      Client& v = conns[static_cast<std::size_t>(best)];
      read_from(v);
      if (v.idle()) return &v;
    }
  }

  void admit(int fd) {
    Client c;
    c.fd = fd;
    c.connected_ns = now_ns;
    c.owner = peer_is_owner(fd);
    int regular = 0, reserved = 0;
    for (const Client& o : conns) {
      if (o.dead) continue;
      ++(o.reserved ? reserved : regular);
    }
    if (regular >= opts.max_clients) {
      Client* victim = idle_victim(false);
      if (!victim && c.owner) {
        c.reserved = true;
        if (reserved >= kReservedSlots) victim = idle_victim(true);
        if (reserved >= kReservedSlots && !victim) c.reserved = false;
      }
      if (victim) {
        close_with(*victim, "closed: every slot is taken and this client sent no request");
        ++evicted;
      } else if (!c.reserved) {
        refuse(fd, "too many clients (max " + std::to_string(opts.max_clients) + ", all busy); try again later");
        ++refused;
        return;
      }
    }
    queue_reply(c, version_json(opts.release));
    conns.push_back(std::move(c));
  }

  void accept_clients() {
    for (;;) {
      const int fd = ::accept4(sock.fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd >= 0) {
        admit(fd);
        continue;
      }
      if (errno != EMFILE && errno != ENFILE) return;  // EAGAIN, or transient: retry next poll
      // The waiting connection keeps the socket readable: without a way to
      // take it off the queue, poll() would return at once, forever.
      const int spare = reserve.take() ? ::accept4(sock.fd, nullptr, nullptr, SOCK_CLOEXEC) : -1;
      if (spare >= 0) {
        refuse(spare, "the daemon is out of file descriptors (RLIMIT_NOFILE); try again later");
        ++no_descriptor;
      }
      if (!reserve.refill()) {
        accept_paused_until_ns = now_ns + kAcceptPauseNs;
        return;
      }
      // Linux reports EMFILE before looking at the queue: an empty one
      // shows only now.
      if (spare < 0) return;
    }
  }

  // Clients that never sent a byte give their slot back after idle_timeout_s.
  void close_idle() {
    if (opts.idle_timeout_s <= 0.0) return;
    const auto limit = static_cast<std::int64_t>(opts.idle_timeout_s * 1e9);
    for (Client& c : conns) {
      if (c.idle() && now_ns - c.connected_ns > limit) {
        close_with(c, "closed: no request within " + std::to_string(static_cast<int>(opts.idle_timeout_s)) + " s");
        ++idle_closed;
      }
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
      const hal::RequestResult result = r.kind == hal::ActivityRequest::Kind::Motion
                                            ? serve_link_motion(opts, r)
                                            : serve_link_activity(activity, activity_number, r, last_sequence,
                                                                  last_wall_ns, opts.log_notice);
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
    now_ns = hal::mono_ns();
    pfds.push_back({sock.fd, static_cast<short>(now_ns >= accept_paused_until_ns ? POLLIN : 0), 0});
    for (const Client& c : conns) {
      short ev = 0;
      if (!c.eof && c.in.size() < kInputCap && c.pending() <= update_limit) ev |= POLLIN;
      if (c.pending() > 0) ev |= POLLOUT;
      pfds.push_back({c.fd, ev, 0});
    }
    const int rc = ::poll(pfds.data(), pfds.size(), timeout_ms);
    snapshot_fresh = false;
    now_ns = hal::mono_ns();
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
    close_idle();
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
  std::string warning;
  m.opts.max_clients = clamp_to_fd_limit(m.opts.max_clients, warning);
  if (!warning.empty() && m.opts.log_warning) m.opts.log_warning(warning);
  if (!m.reserve.refill()) return Status::error("status socket: cannot open /dev/null for the descriptor reserve");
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
