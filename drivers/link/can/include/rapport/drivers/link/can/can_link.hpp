// The SocketCAN link: the messages of rapport/drivers/link/protocol.hpp as
// classic CAN frames (can_layout.hpp, config/rapport.dbc) on a raw socket.
//
// Everything runs on the daemon's link thread. publish() and service() never
// allocate on success (an error's message does) and never wait: every send and receive is MSG_DONTWAIT, and a
// frame the kernel has no room for (ENOBUFS on a CAN interface, EAGAIN on a
// socket pair) is dropped and counted, never queued, so a congested bus
// loses SCORES instead of delaying the next ones.
//
// The socket comes through a seam (CanOpener): the daemon's opens a
// PF_CAN/CAN_RAW socket bound to the interface; tests hand in one end of a
// socketpair(AF_UNIX, SOCK_SEQPACKET) carrying struct can_frame records.
#pragma once

#include <linux/can.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "rapport/drivers/link/can/can_layout.hpp"
#include "rapport/drivers/link/last_ack.hpp"
#include "rapport/drivers/link/small_ring.hpp"
#include "rapport/hal/robot_link.hpp"

namespace rapport::drivers::link {

struct CanOptions {
  std::string interface = "can0";
  std::uint32_t base_id = kCanDefaultBaseId;
  int bitrate = 500'000;  // the interface's (set with ip-link); rapport only reports the load
};

// The bitrates CiA 301 lists for classic CAN.
bool can_bitrate_supported(int bitrate) noexcept;
// Share of the bitrate taken by `people` per frame at `fps` plus the 2 Hz
// heartbeat, worst-case stuffing: what the operator checks the bus against.
double can_bus_load(int bitrate, int people, double fps) noexcept;

// Opens the link's socket: a descriptor carrying struct can_frame records.
using CanOpener = std::function<Result<int>(const CanOptions&)>;
// PF_CAN, SOCK_RAW, CAN_RAW bound to options.interface, receiving the
// controller's ids and every error class.
Result<int> open_socketcan(const CanOptions& options);
// The same socket for the other end (rapport-robot): receiving the robot's
// ids, base_id + 0x00..0x0F.
Result<int> open_socketcan_controller_side(const CanOptions& options);

struct CanCounters {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_dropped = 0;  // the kernel's transmit queue was full
  std::uint64_t scores_sent = 0;     // SCORES with every one of their frames sent
  std::uint64_t scores_dropped = 0;  // SCORES with a frame dropped (the rest of them not sent)
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t acks_sent = 0;
  std::uint64_t summaries_sent = 0;
  std::uint64_t summaries_dropped = 0;  // a frame of it dropped (the rest of it not sent)
  std::uint64_t requests_busy = 0;      // activity and motion requests answered Busy (inbox full)
  std::uint64_t pings = 0, activity_starts = 0, activity_stops = 0, motions = 0;
  std::uint64_t frames_received = 0;  // every record read, errors included
  std::uint64_t foreign = 0;          // another node's traffic, ignored
  std::uint64_t unknown_ids = 0, bad_length = 0, bad_version = 0;
  std::uint64_t bad_value = 0;     // a MOTION whose moving byte is neither 0 nor 1
  std::uint64_t bad_records = 0;   // a read of another size than struct can_frame
  std::uint64_t error_frames = 0;  // CAN_ERR_FLAG frames, bus-off included
  std::uint64_t error_passive = 0;
  std::uint64_t bus_off = 0;
  std::uint64_t opens = 0;
};

class CanLink final : public hal::RobotLink {
 public:
  static constexpr auto kServicePeriod = std::chrono::milliseconds(20);

  explicit CanLink(CanOptions options, CanOpener opener = open_socketcan);
  ~CanLink() override;
  CanLink(const CanLink&) = delete;
  CanLink& operator=(const CanLink&) = delete;

  std::string_view kind() const noexcept override { return "can"; }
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
  CanCounters counters() const noexcept;
  std::size_t report_counters(std::span<hal::LinkCounter> out) const noexcept override;

 private:
  using Clock = std::chrono::steady_clock;
  enum class Sent : std::uint8_t { Ok, Dropped, Failed };
  Status io(Clock::time_point now) noexcept;  // read, answer, heartbeat
  Status receive() noexcept;
  Status on_frame(const can_frame& f) noexcept;
  Sent send(const can_frame& f) noexcept;
  Status send_heartbeat(LinkDaemonState state) noexcept;
  Status send_ack(const Ack& a) noexcept;
  Status failure(const char* what, int err) const;
  static void bump(std::atomic<std::uint64_t>& c) noexcept {
    c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }

  const CanOptions options_;
  const CanOpener opener_;
  int fd_ = -1;
  int send_errno_ = 0;  // of the last Sent::Failed
  RequestInbox inbox_;
  WrittenLog written_;
  LastAck last_ack_;
  Clock::time_point next_heartbeat_{};
  Clock::time_point last_frame_{};
  bool any_frame_ = false;
  std::uint32_t last_sequence_ = 0;

  struct Atomics {
    std::atomic<std::uint64_t> frames_sent{0}, frames_dropped{0}, scores_sent{0}, scores_dropped{0}, heartbeats_sent{0},
        acks_sent{0}, summaries_sent{0}, summaries_dropped{0}, requests_busy{0}, pings{0}, activity_starts{0},
        activity_stops{0}, motions{0}, frames_received{0}, foreign{0}, unknown_ids{0}, bad_length{0}, bad_version{0},
        bad_value{0}, bad_records{0}, error_frames{0}, error_passive{0}, bus_off{0}, opens{0};
  } c_;
};

}  // namespace rapport::drivers::link
