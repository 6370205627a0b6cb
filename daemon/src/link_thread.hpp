// The robot link's own thread: the pipeline offers each frame's people and
// moves on; this thread publishes them in order on the configured
// hal::RobotLink, so a slow, blocked or broken link costs frames of the link,
// never of perception.
//
//   pipeline --offer()--> SpscQueue<LinkFrame> --> link thread --publish()--> controller
//
// A link with a service_period() (a heartbeat, the controller's requests) is
// also given service() that often, frames or not; the thread then sleeps on a
// semaphore with a timeout instead of the bell alone.
//
// A failed open(), publish() or service() is counted; the link is closed and reopened
// every retry_s. While it is down the frames offered meanwhile are thrown
// away (counted), so a link that comes back starts on fresh people rather
// than on a backlog. Invariant once joined: offered = published + dropped.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <semaphore>
#include <span>
#include <string_view>
#include <thread>

#include "rapport/hal/robot_link.hpp"
#include "rapport/realtime/spsc_queue.hpp"

namespace rapport::daemon {

enum class LinkState : std::uint8_t {
  Idle,     // not started
  Opening,  // in open()
  Up,       // publishing
  Down,     // open or publish failed; waiting to reopen
  Stopped   // joined
};
const char* to_string(LinkState s) noexcept;

struct LinkCounters {
  std::uint64_t offered = 0;    // offer() calls
  std::uint64_t published = 0;  // frames the link took
  // Frames that never reached the link: the queue was full, their publish
  // failed, the link was down, or the thread stopped with them queued.
  std::uint64_t dropped = 0;
  std::uint64_t errors = 0;  // failed open() and publish() calls
  std::uint64_t opens = 0;   // successful open() calls (1 + reopens)
  LinkState state = LinkState::Idle;
};

class LinkThread {
 public:
  // How far the link may fall behind the pipeline: about a second at 15 fps.
  static constexpr std::size_t kQueueFrames = 16;

  // `retry_s` <= 0: a failed link stays down until stop.
  LinkThread(std::unique_ptr<hal::RobotLink> link, double retry_s);
  ~LinkThread();  // request_stop() and join()
  LinkThread(const LinkThread&) = delete;
  LinkThread& operator=(const LinkThread&) = delete;

  // Starts the thread, which opens the link (open() may block on I/O, so it
  // never runs on the caller's thread). Once only.
  void start();
  // Prompt: the thread finishes at most the publish() in progress. A driver
  // bounds its own publish() (write timeouts), since nothing can cut it short.
  void request_stop() noexcept;
  void join();  // closes the link

  // Pipeline thread only (the queue's single producer). Copies the frame into
  // the queue; false (and a drop counted) when the queue is full. Never
  // blocks, never allocates, takes no lock.
  bool offer(const hal::LinkFrame& frame) noexcept;

  // Any thread. Each value is one the counter held; the set is not one
  // atomic snapshot (exact once joined).
  LinkCounters counters() const noexcept;
  std::string_view kind() const noexcept { return link_->kind(); }
  // Any thread: the driver's own counters (hal::RobotLink::report_counters).
  std::size_t driver_counters(std::span<hal::LinkCounter> out) const noexcept { return link_->report_counters(out); }

 private:
  void run() noexcept;
  bool pump() noexcept;                                    // publishes until a failure (false) or stop (true)
  bool check(const Status& s, const char* what) noexcept;  // counts and logs a failure
  bool wait_retry() noexcept;                              // false when stopped first
  void discard_queued() noexcept;
  bool stopping() const noexcept { return stop_.load(std::memory_order_acquire); }
  void set_state(LinkState s) noexcept { state_.store(s, std::memory_order_relaxed); }

  std::unique_ptr<hal::RobotLink> link_;
  const double retry_s_;
  std::thread thread_;
  realtime::SpscQueue<hal::LinkFrame, kQueueFrames> queue_;
  hal::LinkFrame frame_{};  // link thread: the frame being published

  // The futex word the link thread sleeps on when the queue is empty; every
  // offer() and the stop request bump it (see offer()).
  std::atomic<std::uint32_t> bell_{0};
  std::atomic<bool> stop_{false};
  // Rung beside the bell for a link that wants service() between frames.
  const bool serviced_;
  std::counting_semaphore<> wake_{0};
  std::atomic<LinkState> state_{LinkState::Idle};

  // Statistics. Each has one writer, named beside it, so a relaxed load and
  // store does instead of an RMW; readers only need some recent value.
  std::atomic<std::uint64_t> offered_{0};    // pipeline
  std::atomic<std::uint64_t> full_{0};       // pipeline: queue full
  std::atomic<std::uint64_t> published_{0};  // link thread
  std::atomic<std::uint64_t> lost_{0};       // link thread: failed publish, link down, stop
  std::atomic<std::uint64_t> errors_{0};     // link thread
  std::atomic<std::uint64_t> opens_{0};      // link thread
};

}  // namespace rapport::daemon
