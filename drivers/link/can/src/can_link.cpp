#include "rapport/drivers/link/can/can_link.hpp"

#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>
#include <utility>

#include "rapport/hal/clock.hpp"

namespace rapport::drivers::link {

namespace {

constexpr int kBitrates[] = {10'000, 20'000, 50'000, 100'000, 125'000, 250'000, 500'000, 800'000, 1'000'000};

std::string errno_text(int err) {
  // error_code's message, since strerror() is not thread-safe.
  return std::error_code(err, std::generic_category()).message();
}

}  // namespace

bool can_bitrate_supported(int bitrate) noexcept {
  for (const int b : kBitrates)
    if (b == bitrate) return true;
  return false;
}

double can_bus_load(int bitrate, int people, double fps) noexcept {
  if (bitrate <= 0) return 0.0;
  const double scores = fps * (1 + people) * can_frame_bits(CAN_MAX_DLEN);
  const double heartbeat = 1e9 / static_cast<double>(kHeartbeatPeriodNs) * can_frame_bits(CAN_MAX_DLEN);
  return (scores + heartbeat) / bitrate;
}

namespace {

// A raw socket on o.interface that receives the standard data frames of one
// half of the link's id range, from `first` (base + 0x00 or base + 0x10),
// and every error class.
Result<int> open_socketcan_half(const CanOptions& o, std::uint32_t first) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return Result<int>::error("socket(PF_CAN, SOCK_RAW, CAN_RAW): " + errno_text(errno));
  auto fail = [&](const std::string& what) {
    const int err = errno;
    ::close(fd);
    return Result<int>::error(o.interface + ": " + what + ": " + errno_text(err));
  };
  const unsigned index = if_nametoindex(o.interface.c_str());
  if (index == 0) return fail("no such interface");
  // Only one half of the id range, standard data frames only (the flags in
  // the mask must match, and they are clear in the id).
  can_filter filter{};
  filter.can_id = o.base_id + first;
  filter.can_mask = (CAN_SFF_MASK & ~(kCanIdSpan - kCanFromController - 1)) | CAN_EFF_FLAG | CAN_RTR_FLAG;
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter) != 0) return fail("CAN_RAW_FILTER");
  // Every error class, bus-off above all: the link counts them and reopens.
  const can_err_mask_t errors = CAN_ERR_MASK;
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors) != 0) return fail("CAN_RAW_ERR_FILTER");
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) return fail("bind");
  return fd;
}

}  // namespace

Result<int> open_socketcan(const CanOptions& o) { return open_socketcan_half(o, kCanFromController); }

Result<int> open_socketcan_controller_side(const CanOptions& o) { return open_socketcan_half(o, 0); }

CanLink::CanLink(CanOptions options, CanOpener opener) : options_(std::move(options)), opener_(std::move(opener)) {}

CanLink::~CanLink() { close(); }

Status CanLink::failure(const char* what, int err) const {
  return Status::error(options_.interface + ": " + what + (err ? ": " + errno_text(err) : ""));
}

Status CanLink::open() {
  close();
  auto fd = opener_(options_);
  if (!fd) return Status::error(fd.message());
  fd_ = fd.value();
  next_heartbeat_ = Clock::now();  // the first heartbeat at once: "up"
  any_frame_ = false;
  inbox_.clear();
  written_.clear();
  bump(c_.opens);
  return Status::ok();
}

void CanLink::close() noexcept {
  if (fd_ < 0) return;
  (void)send_heartbeat(LinkDaemonState::Stopping);  // best effort: tell the controller we are going
  ::close(fd_);
  fd_ = -1;
}

CanLink::Sent CanLink::send(const can_frame& f) noexcept {
  for (;;) {
    // MSG_NOSIGNAL: a socket pair whose peer closed answers EPIPE, not SIGPIPE.
    const ssize_t n = ::send(fd_, &f, sizeof f, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(sizeof f)) {
      bump(c_.frames_sent);
      return Sent::Ok;
    }
    if (n < 0 && errno == EINTR) continue;
    // A CAN interface's queue answers ENOBUFS when full (and poll() says
    // nothing useful about it), a socket pair EAGAIN: both are a busy bus.
    if (n < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EWOULDBLOCK)) {
      bump(c_.frames_dropped);
      return Sent::Dropped;
    }
    send_errno_ = n < 0 ? errno : EIO;
    return Sent::Failed;
  }
}

Status CanLink::send_heartbeat(LinkDaemonState state) noexcept {
  Heartbeat h;
  h.state = state;
  h.last_sequence = last_sequence_;
  const auto k = counters();
  h.dropped = static_cast<std::uint16_t>(k.scores_dropped);
  h.rx_errors = static_cast<std::uint16_t>(k.unknown_ids + k.bad_length + k.bad_version + k.bad_value + k.bad_records);
  switch (send(can_encode(h, options_.base_id))) {
    case Sent::Ok: bump(c_.heartbeats_sent); return Status::ok();
    case Sent::Dropped: return Status::ok();
    case Sent::Failed: break;
  }
  return failure("send", send_errno_);
}

Status CanLink::publish(const hal::LinkFrame& frame) noexcept {
  if (fd_ < 0) return failure("not open", 0);
  const auto now = Clock::now();
  can_frame frames[1 + hal::kMaxPeople];
  const std::size_t n = can_encode(to_scores(frame), options_.base_id, frames);
  bool complete = true;
  for (std::size_t i = 0; i < n && complete; ++i) {
    const Sent s = send(frames[i]);
    if (s == Sent::Failed) return failure("send", send_errno_);
    // The controller sees fewer person frames than the count announced,
    // which is what the frame lost; the rest would only pile up behind it.
    complete = s == Sent::Ok;
  }
  bump(complete ? c_.scores_sent : c_.scores_dropped);
  if (complete) written_.push_overwriting({frame.capture_wall_ns, hal::wall_ns()});
  last_sequence_ = static_cast<std::uint32_t>(frame.sequence);
  last_frame_ = now;
  any_frame_ = true;
  return io(now);
}

Status CanLink::service() noexcept {
  if (fd_ < 0) return failure("not open", 0);
  return io(Clock::now());
}

Status CanLink::io(Clock::time_point now) noexcept {
  if (Status s = receive(); !s) return s;
  if (now < next_heartbeat_) return Status::ok();
  const LinkDaemonState state = !any_frame_                                               ? LinkDaemonState::Starting
                                : now - last_frame_ >= std::chrono::nanoseconds(kStallNs) ? LinkDaemonState::Stalled
                                                                                          : LinkDaemonState::Running;
  // Keeps the 2 Hz phase; after a long gap, starts afresh instead of bursting.
  next_heartbeat_ += std::chrono::nanoseconds(kHeartbeatPeriodNs);
  if (next_heartbeat_ <= now) next_heartbeat_ = now + std::chrono::nanoseconds(kHeartbeatPeriodNs);
  return send_heartbeat(state);
}

Status CanLink::receive() noexcept {
  for (;;) {
    // Room for a CAN FD record, so one is seen whole and counted as bad
    // rather than read cut to the size of a classic frame.
    canfd_frame buf{};
    const ssize_t n = ::recv(fd_, &buf, sizeof buf, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) return Status::ok();
      return failure("recv", errno);
    }
    // A CAN socket never reads 0 bytes; a socket pair does once its peer is gone.
    if (n == 0) return failure("the peer closed the socket", 0);
    bump(c_.frames_received);
    if (n != static_cast<ssize_t>(sizeof(can_frame))) {
      bump(c_.bad_records);
      continue;
    }
    can_frame f{};
    std::memcpy(&f, &buf, sizeof f);
    if (Status s = on_frame(f); !s) return s;
  }
}

Status CanLink::on_frame(const can_frame& f) noexcept {
  if (f.can_id & CAN_ERR_FLAG) {
    bump(c_.error_frames);
    if ((f.can_id & CAN_ERR_CRTL) && (f.data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)))
      bump(c_.error_passive);
    if (f.can_id & CAN_ERR_BUSOFF) {
      bump(c_.bus_off);
      // The controller stopped sending. Reopening resumes once the interface
      // restarts (ip link ... restart-ms, or by hand); until then open() or
      // the first send fails, and the link thread keeps retrying.
      return failure("bus-off", 0);
    }
    return Status::ok();
  }
  Request q;
  switch (can_classify(f, options_.base_id, q)) {
    case CanRx::Foreign: bump(c_.foreign); return Status::ok();
    case CanRx::Unknown: bump(c_.unknown_ids); return Status::ok();
    case CanRx::BadLength: bump(c_.bad_length); return Status::ok();
    case CanRx::BadVersion: bump(c_.bad_version); return Status::ok();
    case CanRx::BadValue: bump(c_.bad_value); return Status::ok();
    case CanRx::Request: break;
  }
  const Command c = q.command;
  bump(c == Command::Ping            ? c_.pings
       : c == Command::ActivityStart ? c_.activity_starts
       : c == Command::ActivityStop  ? c_.activity_stops
                                     : c_.motions);
  // Activities and motion are the daemon's to act on: it answers through answer().
  if (hal::ActivityRequest r; to_activity_request(q, r)) {
    if (inbox_.push(r)) return Status::ok();
    bump(c_.requests_busy);
    return send_ack(to_ack(r, hal::RequestResult::Busy));
  }
  return send_ack({c, q.tag, AckResult::Ok});
}

Status CanLink::send_ack(const Ack& a) noexcept {
  switch (send(can_encode(a, options_.base_id))) {
    case Sent::Ok:
      bump(c_.acks_sent);
      last_ack_.record(a);
      return Status::ok();
    case Sent::Dropped: return Status::ok();
    case Sent::Failed: break;
  }
  return failure("send", send_errno_);
}

bool CanLink::next_request(hal::ActivityRequest& out) noexcept { return inbox_.pop(out); }

bool CanLink::next_written(std::int64_t& capture_wall_ns, std::int64_t& written_wall_ns) noexcept {
  return pop_written(written_, capture_wall_ns, written_wall_ns);
}

Status CanLink::answer(const hal::ActivityRequest& request, hal::RequestResult result) noexcept {
  if (fd_ < 0) return failure("not open", 0);
  return send_ack(to_ack(request, result));
}

Status CanLink::send_summary(const hal::ActivitySummary& summary) noexcept {
  if (fd_ < 0) return failure("not open", 0);
  can_frame frames[1 + kMaxSummaryPeople];
  const std::size_t n = can_encode(to_wire(summary), options_.base_id, frames);
  for (std::size_t i = 0; i < n; ++i) {
    const Sent s = send(frames[i]);
    if (s == Sent::Failed) return failure("send", send_errno_);
    if (s == Sent::Dropped) {
      // As for SCORES: the controller sees fewer person frames than announced.
      bump(c_.summaries_dropped);
      return Status::ok();
    }
  }
  bump(c_.summaries_sent);
  return Status::ok();
}

CanCounters CanLink::counters() const noexcept {
  constexpr auto r = std::memory_order_relaxed;
  CanCounters k;
  k.frames_sent = c_.frames_sent.load(r);
  k.frames_dropped = c_.frames_dropped.load(r);
  k.scores_sent = c_.scores_sent.load(r);
  k.scores_dropped = c_.scores_dropped.load(r);
  k.heartbeats_sent = c_.heartbeats_sent.load(r);
  k.acks_sent = c_.acks_sent.load(r);
  k.summaries_sent = c_.summaries_sent.load(r);
  k.summaries_dropped = c_.summaries_dropped.load(r);
  k.requests_busy = c_.requests_busy.load(r);
  k.pings = c_.pings.load(r);
  k.activity_starts = c_.activity_starts.load(r);
  k.activity_stops = c_.activity_stops.load(r);
  k.motions = c_.motions.load(r);
  k.frames_received = c_.frames_received.load(r);
  k.foreign = c_.foreign.load(r);
  k.unknown_ids = c_.unknown_ids.load(r);
  k.bad_length = c_.bad_length.load(r);
  k.bad_version = c_.bad_version.load(r);
  k.bad_value = c_.bad_value.load(r);
  k.bad_records = c_.bad_records.load(r);
  k.error_frames = c_.error_frames.load(r);
  k.error_passive = c_.error_passive.load(r);
  k.bus_off = c_.bus_off.load(r);
  k.opens = c_.opens.load(r);
  return k;
}

std::size_t CanLink::report_counters(std::span<hal::LinkCounter> out) const noexcept {
  const CanCounters k = counters();
  return hal::put_counters(out, {{"frames_sent", k.frames_sent},
                                 {"frames_dropped", k.frames_dropped},
                                 {"scores_sent", k.scores_sent},
                                 {"scores_dropped", k.scores_dropped},
                                 {"heartbeats_sent", k.heartbeats_sent},
                                 {"acks_sent", k.acks_sent},
                                 {"summaries_sent", k.summaries_sent},
                                 {"summaries_dropped", k.summaries_dropped},
                                 {"requests_busy", k.requests_busy},
                                 {"pings", k.pings},
                                 {"activity_starts", k.activity_starts},
                                 {"activity_stops", k.activity_stops},
                                 {"motions", k.motions},
                                 {"frames_received", k.frames_received},
                                 {"foreign", k.foreign},
                                 {"unknown_ids", k.unknown_ids},
                                 {"bad_length", k.bad_length},
                                 {"bad_version", k.bad_version},
                                 {"bad_value", k.bad_value},
                                 {"bad_records", k.bad_records},
                                 {"error_frames", k.error_frames},
                                 {"error_passive", k.error_passive},
                                 {"bus_off", k.bus_off}});
}

}  // namespace rapport::drivers::link
