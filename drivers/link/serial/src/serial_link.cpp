#include "rapport/drivers/link/serial/serial_link.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "rapport/hal/clock.hpp"

namespace rapport::drivers::link {

namespace {

// The bucket holds a little more than two four-person SCORES frames, so
// frame-time jitter does not decimate, but a line that is too slow loses
// frames within a fraction of a second instead of falling behind.
constexpr double kBurstBytes = 128.0;

speed_t to_speed(int baud) noexcept {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    default: return B0;
  }
}

int poll_ms(std::chrono::steady_clock::duration d) noexcept {
  const auto ms = std::chrono::ceil<std::chrono::milliseconds>(d).count();
  return ms <= 0 ? 0 : static_cast<int>(ms);
}

}  // namespace

bool serial_baud_supported(int baud) noexcept { return to_speed(baud) != B0; }

double serial_bytes_per_s(const SerialOptions& o) noexcept {
  const int bits = 10 + (o.parity == SerialOptions::Parity::None ? 0 : 1);
  return static_cast<double>(o.baud) / bits;
}

SerialLink::SerialLink(SerialOptions options)
    : options_(std::move(options)), budget_bytes_per_s_(kLineShare * serial_bytes_per_s(options_)) {}

SerialLink::~SerialLink() { close(); }

Status SerialLink::failure(const char* what, int err) const {
  // error_code's message, since strerror() is not thread-safe.
  return Status::error(options_.device + ": " + what +
                       (err ? ": " + std::error_code(err, std::generic_category()).message() : ""));
}

Result<int> open_raw_tty(const SerialOptions& o) {
  const auto fail = [&](const char* what, int fd, int err) {
    if (fd >= 0) ::close(fd);
    return Result<int>::error(o.device + ": " + what + ": " + std::error_code(err, std::generic_category()).message());
  };
  // O_NONBLOCK: neither a modem line without carrier nor a full transmit
  // queue may hold the caller.
  const int fd = ::open(o.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return fail("open", -1, errno);
  termios t{};
  if (!isatty(fd) || tcgetattr(fd, &t) != 0) return fail("not a terminal", fd, errno);
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;  // no modem control: a bare PeopleBot port has no DCD
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS | PARENB | PARODD);
  if (o.parity != SerialOptions::Parity::None) {
    t.c_cflag |= PARENB;
    if (o.parity == SerialOptions::Parity::Odd) t.c_cflag |= PARODD;
    t.c_iflag |= INPCK;  // a parity error then is a bad byte, which the checksum catches
  }
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  cfsetispeed(&t, to_speed(o.baud));
  cfsetospeed(&t, to_speed(o.baud));
  if (tcsetattr(fd, TCSANOW, &t) != 0) return fail("tcsetattr", fd, errno);
  return fd;
}

Status SerialLink::open() {
  close();
  auto opened = open_raw_tty(options_);
  if (!opened) return Status::error(opened.message());
  const int fd = opened.value();
  (void)tcflush(fd, TCIOFLUSH);  // what an earlier user left on the line
  fd_ = fd;
  decoder_.reset();
  inbox_.clear();
  in_flight_.clear();
  written_.clear();
  queued_bytes_ = written_bytes_ = 0;
  tx_len_ = 0;
  tokens_ = kBurstBytes;
  refilled_ = next_heartbeat_ = Clock::now();  // the first heartbeat at once: "up"
  any_frame_ = false;
  bump(c_.opens);
  return Status::ok();
}

void SerialLink::close() noexcept {
  if (fd_ < 0) return;
  // Best effort, briefly: tell the controller we are going.
  Heartbeat h;
  h.state = LinkDaemonState::Stopping;
  h.last_sequence = last_sequence_;
  std::uint8_t payload[kHeartbeatBytes];
  bump(queue(Command::Heartbeat, {payload, encode(h, payload)}, false) ? c_.heartbeats_sent : c_.heartbeats_tx_full);
  (void)flush(Clock::now() + std::chrono::milliseconds(5));
  ::close(fd_);
  fd_ = -1;
}

void SerialLink::refill(Clock::time_point now) noexcept {
  const double dt = std::chrono::duration<double>(now - refilled_).count();
  refilled_ = now;
  tokens_ = std::min(kBurstBytes, tokens_ + dt * budget_bytes_per_s_);
}

bool SerialLink::queue(Command c, std::span<const std::uint8_t> payload, bool budgeted) noexcept {
  std::uint8_t frame[kMaxFrame];
  const std::size_t n = arcos_encode(static_cast<std::uint8_t>(c), payload, frame);
  if (n == 0) return false;
  if (budgeted && tokens_ < static_cast<double>(n)) {
    bump(c_.scores_decimated);
    return false;
  }
  if (tx_len_ + n > sizeof tx_) {
    if (budgeted) bump(c_.scores_tx_full);
    return false;
  }
  // Replies and heartbeats spend the budget too, so SCORES make room for
  // them, but are never refused by it: they are small and rare.
  tokens_ = std::max(-kBurstBytes, tokens_ - static_cast<double>(n));
  std::memcpy(tx_ + tx_len_, frame, n);
  tx_len_ += n;
  queued_bytes_ += n;
  return true;
}

Status SerialLink::publish(const hal::LinkFrame& frame) noexcept {
  const auto now = Clock::now();
  refill(now);
  const Scores s = to_scores(frame);
  std::uint8_t payload[kScoresHeaderBytes + hal::kMaxPeople * kScoresPersonBytes];
  if (queue(Command::Scores, {payload, encode(s, payload)}, true)) {
    bump(c_.scores_sent);
    // A full ring (a line stuck for 32 frames) forgets the oldest's timing.
    in_flight_.push_overwriting({queued_bytes_, frame.capture_wall_ns});
  }
  last_sequence_ = static_cast<std::uint32_t>(frame.sequence);
  last_frame_ = now;
  any_frame_ = true;
  return io(now);
}

Status SerialLink::service() noexcept {
  const auto now = Clock::now();
  refill(now);
  return io(now);
}

Status SerialLink::io(Clock::time_point now) noexcept {
  if (fd_ < 0) return Status::error(options_.device + ": not open");
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, 0) < 0 && errno != EINTR) return failure("poll", errno);
  // A USB adapter unplugged, or a pty whose other side closed.
  if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) return failure("hang-up: the device went away", 0);
  if (p.revents & POLLIN)
    if (Status s = read_line(); !s) return s;
  if (now >= next_heartbeat_) {
    Heartbeat h;
    h.state = !any_frame_                                               ? LinkDaemonState::Starting
              : now - last_frame_ >= std::chrono::nanoseconds(kStallNs) ? LinkDaemonState::Stalled
                                                                        : LinkDaemonState::Running;
    h.last_sequence = last_sequence_;
    const auto k = counters();
    h.dropped = static_cast<std::uint16_t>(k.scores_decimated + k.scores_tx_full);
    h.rx_errors = static_cast<std::uint16_t>(k.rx.bad_count + k.rx.bad_checksum + k.rx.bad_message +
                                             k.unknown_commands);
    std::uint8_t payload[kHeartbeatBytes];
    bump(queue(Command::Heartbeat, {payload, encode(h, payload)}, false) ? c_.heartbeats_sent : c_.heartbeats_tx_full);
    // Keeps the 2 Hz phase; after a long gap, starts afresh instead of bursting.
    next_heartbeat_ += std::chrono::nanoseconds(kHeartbeatPeriodNs);
    if (next_heartbeat_ <= now) next_heartbeat_ = now + std::chrono::nanoseconds(kHeartbeatPeriodNs);
  }
  return flush(now + kWriteWait);
}

Status SerialLink::read_line() noexcept {
  std::uint8_t buf[256];
  for (;;) {
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      return failure("read", errno);
    }
    if (n == 0) break;  // VMIN = VTIME = 0: nothing more for now
    decoder_.feed(
        {buf, static_cast<std::size_t>(n)}, [](const ArcosFrame& f) { return well_formed(f.command, f.payload); },
        [this](const ArcosFrame& f) { on_message(f); });
  }
  const ArcosCounters& d = decoder_.counters();
  c_.rx_bytes.store(d.bytes, std::memory_order_relaxed);
  c_.rx_frames.store(d.frames, std::memory_order_relaxed);
  c_.rx_frame_bytes.store(d.frame_bytes, std::memory_order_relaxed);
  c_.rx_garbage.store(d.garbage_bytes, std::memory_order_relaxed);
  c_.rx_bad_count.store(d.bad_count, std::memory_order_relaxed);
  c_.rx_bad_checksum.store(d.bad_checksum, std::memory_order_relaxed);
  c_.rx_bad_message.store(d.bad_message, std::memory_order_relaxed);
  return Status::ok();
}

void SerialLink::on_message(const ArcosFrame& f) noexcept {
  const auto c = static_cast<Command>(f.command);
  Request q;
  if (!is_request(c)) {
    bump(c_.unknown_commands);
    return;
  }
  if (!decode(c, f.payload, q)) return;  // well_formed() already refused it
  bump(c == Command::Ping            ? c_.pings
       : c == Command::ActivityStart ? c_.activity_starts
       : c == Command::ActivityStop  ? c_.activity_stops
                                     : c_.motions);
  // Activities and motion are the daemon's to act on: it answers through answer().
  if (hal::ActivityRequest r; to_activity_request(q, r)) {
    if (inbox_.push(r)) return;
    bump(c_.requests_busy);
    send_ack(to_ack(r, hal::RequestResult::Busy));
    return;
  }
  send_ack({c, q.tag, AckResult::Ok});
}

void SerialLink::send_ack(const Ack& a) noexcept {
  std::uint8_t payload[kAckBytes];
  if (queue(Command::Ack, {payload, encode(a, payload)}, false)) {
    bump(c_.acks_sent);
    last_ack_.record(a);
  } else {
    bump(c_.acks_tx_full);  // the line is stuck: the controller's timeout covers it
  }
}

bool SerialLink::next_request(hal::ActivityRequest& out) noexcept { return inbox_.pop(out); }

bool SerialLink::next_written(std::int64_t& capture_wall_ns, std::int64_t& written_wall_ns) noexcept {
  return pop_written(written_, capture_wall_ns, written_wall_ns);
}

Status SerialLink::answer(const hal::ActivityRequest& request, hal::RequestResult result) noexcept {
  if (fd_ < 0) return Status::error(options_.device + ": not open");
  send_ack(to_ack(request, result));
  return flush(Clock::now() + kWriteWait);
}

Status SerialLink::send_summary(const hal::ActivitySummary& summary) noexcept {
  if (fd_ < 0) return Status::error(options_.device + ": not open");
  const ActivitySummary a = to_wire(summary);
  std::uint8_t payload[kMaxPayload];
  // Like a heartbeat, outside the SCORES budget: rare and not to be lost.
  if (queue(Command::ActivitySummary, {payload, encode(a, payload)}, false)) bump(c_.summaries_sent);
  else bump(c_.summaries_tx_full);
  return flush(Clock::now() + kWriteWait);
}

Status SerialLink::flush(Clock::time_point until) noexcept {
  while (tx_len_ > 0) {
    const ssize_t n = ::write(fd_, tx_, tx_len_);
    if (n > 0) {
      const auto k = static_cast<std::size_t>(n);
      std::memmove(tx_, tx_ + k, tx_len_ - k);
      tx_len_ -= k;
      bump(c_.bytes_written, k);
      written_bytes_ += k;
      for (const InFlight* f; (f = in_flight_.front()) && f->end <= written_bytes_; in_flight_.drop_front())
        written_.push_overwriting({f->capture_wall_ns, hal::wall_ns()});
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) return failure("write", errno);
    // The line is full: wait a bounded time, then leave the rest for later.
    const int ms = poll_ms(until - Clock::now());
    if (ms == 0) break;
    pollfd p{fd_, POLLOUT, 0};
    if (::poll(&p, 1, ms) < 0 && errno != EINTR) return failure("poll", errno);
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) return failure("hang-up: the device went away", 0);
  }
  return Status::ok();
}

SerialCounters SerialLink::counters() const noexcept {
  constexpr auto r = std::memory_order_relaxed;
  SerialCounters k;
  k.scores_sent = c_.scores_sent.load(r);
  k.scores_decimated = c_.scores_decimated.load(r);
  k.scores_tx_full = c_.scores_tx_full.load(r);
  k.heartbeats_sent = c_.heartbeats_sent.load(r);
  k.acks_sent = c_.acks_sent.load(r);
  k.acks_tx_full = c_.acks_tx_full.load(r);
  k.heartbeats_tx_full = c_.heartbeats_tx_full.load(r);
  k.summaries_sent = c_.summaries_sent.load(r);
  k.summaries_tx_full = c_.summaries_tx_full.load(r);
  k.requests_busy = c_.requests_busy.load(r);
  k.pings = c_.pings.load(r);
  k.activity_starts = c_.activity_starts.load(r);
  k.activity_stops = c_.activity_stops.load(r);
  k.motions = c_.motions.load(r);
  k.unknown_commands = c_.unknown_commands.load(r);
  k.bytes_written = c_.bytes_written.load(r);
  k.opens = c_.opens.load(r);
  k.rx.bytes = c_.rx_bytes.load(r);
  k.rx.frames = c_.rx_frames.load(r);
  k.rx.frame_bytes = c_.rx_frame_bytes.load(r);
  k.rx.garbage_bytes = c_.rx_garbage.load(r);
  k.rx.bad_count = c_.rx_bad_count.load(r);
  k.rx.bad_checksum = c_.rx_bad_checksum.load(r);
  k.rx.bad_message = c_.rx_bad_message.load(r);
  return k;
}

std::size_t SerialLink::report_counters(std::span<hal::LinkCounter> out) const noexcept {
  const SerialCounters k = counters();
  return hal::put_counters(out, {{"scores_sent", k.scores_sent},
                                 {"scores_decimated", k.scores_decimated},
                                 {"scores_tx_full", k.scores_tx_full},
                                 {"heartbeats_sent", k.heartbeats_sent},
                                 {"acks_sent", k.acks_sent},
                                 {"acks_tx_full", k.acks_tx_full},
                                 {"heartbeats_tx_full", k.heartbeats_tx_full},
                                 {"summaries_sent", k.summaries_sent},
                                 {"summaries_tx_full", k.summaries_tx_full},
                                 {"requests_busy", k.requests_busy},
                                 {"pings", k.pings},
                                 {"activity_starts", k.activity_starts},
                                 {"activity_stops", k.activity_stops},
                                 {"motions", k.motions},
                                 {"unknown_commands", k.unknown_commands},
                                 {"bytes_written", k.bytes_written},
                                 {"rx_bytes", k.rx.bytes},
                                 {"rx_frames", k.rx.frames},
                                 {"rx_garbage_bytes", k.rx.garbage_bytes},
                                 {"rx_bad_count", k.rx.bad_count},
                                 {"rx_bad_checksum", k.rx.bad_checksum},
                                 {"rx_bad_message", k.rx.bad_message}});
}

}  // namespace rapport::drivers::link
