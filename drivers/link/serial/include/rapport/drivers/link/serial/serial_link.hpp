// The PeopleBot serial link: the messages of rapport/drivers/link/protocol.hpp
// in ARCOS framing on a tty (drivers/link/PROTOCOL.md).
//
// Everything runs on the daemon's link thread. publish() and service() never
// allocate on success and never wait longer than kWriteWait: the line is
// written non-blocking from a fixed buffer. The line rate is a budget: SCORES
// that would take more than kLineShare of the configured baud are not sent
// (decimated, counted), so nothing queues behind a slow line.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

#include "rapport/drivers/link/arcos.hpp"
#include "rapport/drivers/link/last_ack.hpp"
#include "rapport/drivers/link/protocol.hpp"
#include "rapport/drivers/link/small_ring.hpp"
#include "rapport/hal/robot_link.hpp"

namespace rapport::drivers::link {

struct SerialOptions {
  enum class Parity : std::uint8_t { None, Even, Odd };
  std::string device = "/dev/ttyUSB0";
  int baud = 9600;
  Parity parity = Parity::None;
};

// The bauds termios offers that a PeopleBot or a USB adapter uses.
bool serial_baud_supported(int baud) noexcept;
// Opens the device raw with termios (8 data bits, the parity, 1 stop bit,
// no flow control, CLOCAL, non-blocking): the link's side and rapport-robot's.
Result<int> open_raw_tty(const SerialOptions& o);
// Bytes per second on the line: 1 start, 8 data, the parity bit, 1 stop.
double serial_bytes_per_s(const SerialOptions& o) noexcept;

struct SerialCounters {
  std::uint64_t scores_sent = 0;
  std::uint64_t scores_decimated = 0;  // over the line budget
  std::uint64_t scores_tx_full = 0;    // the transmit buffer had no room (line stuck)
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t acks_sent = 0;
  // ACKs and heartbeats that found the transmit buffer full (a stuck line):
  // not sent, never queued without bound.
  std::uint64_t acks_tx_full = 0, heartbeats_tx_full = 0;
  std::uint64_t summaries_sent = 0;
  std::uint64_t summaries_tx_full = 0;  // the transmit buffer had no room: that summary was lost
  std::uint64_t requests_busy = 0;      // activity and motion requests answered Busy (inbox full)
  std::uint64_t pings = 0, activity_starts = 0, activity_stops = 0, motions = 0;
  std::uint64_t unknown_commands = 0;  // well-framed, an id the robot does not take
  // The framing: bytes, frames, garbage, bad count, bad checksum, and
  // bad_message (a right checksum, a known id, a wrong version or length).
  ArcosCounters rx;
  std::uint64_t bytes_written = 0;
  std::uint64_t opens = 0;
};

class SerialLink final : public hal::RobotLink {
 public:
  static constexpr double kLineShare = 0.8;
  static constexpr auto kWriteWait = std::chrono::milliseconds(20);
  static constexpr auto kServicePeriod = std::chrono::milliseconds(20);

  explicit SerialLink(SerialOptions options);
  ~SerialLink() override;
  SerialLink(const SerialLink&) = delete;
  SerialLink& operator=(const SerialLink&) = delete;

  std::string_view kind() const noexcept override { return "serial"; }
  Status open() override;
  Status publish(const hal::LinkFrame& frame) noexcept override;
  void close() noexcept override;
  std::chrono::milliseconds service_period() const noexcept override { return kServicePeriod; }
  Status service() noexcept override;
  bool next_request(hal::ActivityRequest& out) noexcept override;
  Status answer(const hal::ActivityRequest& request, hal::RequestResult result) noexcept override;
  Status send_summary(const hal::ActivitySummary& summary) noexcept override;
  bool next_written(std::int64_t& capture_wall_ns, std::int64_t& written_wall_ns) noexcept override;
  bool last_ack(hal::LinkAck& out) const noexcept override { return last_ack_.read(out); }

  // Any thread; each value one the counter held (single writer: the link thread).
  SerialCounters counters() const noexcept;
  std::size_t report_counters(std::span<hal::LinkCounter> out) const noexcept override;

 private:
  using Clock = std::chrono::steady_clock;
  Status io(Clock::time_point now) noexcept;  // read, answer, heartbeat, flush
  Status read_line() noexcept;
  void on_message(const ArcosFrame& f) noexcept;
  void send_ack(const Ack& a) noexcept;
  bool queue(Command c, std::span<const std::uint8_t> payload, bool budgeted) noexcept;
  Status flush(Clock::time_point until) noexcept;
  void refill(Clock::time_point now) noexcept;
  Status failure(const char* what, int err) const;
  void bump(std::atomic<std::uint64_t>& c, std::uint64_t n = 1) noexcept {
    c.store(c.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
  }

  const SerialOptions options_;
  const double budget_bytes_per_s_;
  int fd_ = -1;
  ArcosDecoder decoder_;
  RequestInbox inbox_;
  // The SCORES in tx_ not yet written whole: where each ends in the line's
  // byte stream, and its capture time; written ones go to written_.
  struct InFlight {
    std::uint64_t end = 0;
    std::int64_t capture_wall_ns = 0;
  };
  SmallRing<InFlight, 32> in_flight_;
  WrittenLog written_;
  LastAck last_ack_;
  std::uint64_t queued_bytes_ = 0, written_bytes_ = 0;  // since open
  // Transmit: whole frames waiting for the line, written from the front.
  std::uint8_t tx_[512] = {};
  std::size_t tx_len_ = 0;
  double tokens_ = 0.0;  // line budget left, bytes (token bucket)
  Clock::time_point refilled_{};
  Clock::time_point next_heartbeat_{};
  Clock::time_point last_frame_{};
  bool any_frame_ = false;
  std::uint32_t last_sequence_ = 0;

  struct Atomics {
    std::atomic<std::uint64_t> scores_sent{0}, scores_decimated{0}, scores_tx_full{0}, heartbeats_sent{0}, acks_sent{0},
        acks_tx_full{0}, heartbeats_tx_full{0}, summaries_sent{0}, summaries_tx_full{0}, requests_busy{0}, pings{0},
        activity_starts{0}, activity_stops{0}, motions{0}, unknown_commands{0}, bytes_written{0}, opens{0};
    std::atomic<std::uint64_t> rx_bytes{0}, rx_frames{0}, rx_frame_bytes{0}, rx_garbage{0}, rx_bad_count{0},
        rx_bad_checksum{0}, rx_bad_message{0};
  } c_;
};

}  // namespace rapport::drivers::link
