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
// The controller's activity requests go the other way, to the status
// thread, which keeps the activity (as for ?ACTIVITY), and its answers and
// the summary of every activity that stops come back:
//
//   driver --next_request()--> link thread --SpscQueue<ActivityRequest>--> status thread
//   status thread --SpscQueue<LinkReply>--> link thread --answer(), send_summary()--> controller
//
// A full queue refuses the newest frame (counted): only the link thread may
// take from it. That thread drops the oldest instead once it can: a queued
// frame more than 0.5 s old with a newer one behind it is not sent (counted),
// so a link back from a stall resumes with fresh people, not a backlog.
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

#include "rapport/daemon/status_server.hpp"
#include "rapport/hal/robot_link.hpp"
#include "rapport/realtime/latency_histogram.hpp"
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
  // Frames that never reached the link: the queue was full, they were
  // stale behind newer ones, their publish failed, the link was down, or
  // the thread stopped with them queued.
  std::uint64_t dropped = 0;
  std::uint64_t errors = 0;  // failed open() and publish() calls
  std::uint64_t opens = 0;   // successful open() calls (1 + reopens)
  // The controller's activity requests: handed to the daemon, answered Busy
  // here (the daemon's queue was full), answers lost (the link went down
  // before they were sent), summaries sent and lost (a newer one replaced
  // it while the link was down, or the reply queue was full).
  std::uint64_t requests = 0, requests_busy = 0, answers_lost = 0;
  std::uint64_t summaries_sent = 0, summaries_lost = 0;
  // Capture -> the SCORES' last byte written (hal::RobotLink::next_written),
  // over the last kLatencyWindow to 2 x kLatencyWindow frames; samples ever.
  std::int64_t latency_p50_ns = 0, latency_p99_ns = 0, latency_max_ns = 0;
  std::uint64_t latency_samples = 0;
  LinkState state = LinkState::Idle;
};

// What the status thread sends back to the link: an answer to one of the
// controller's requests, or an activity's summary.
struct LinkReply {
  bool is_summary = false;
  hal::ActivityRequest request{};
  hal::RequestResult result = hal::RequestResult::Done;
  hal::ActivitySummary summary{};
};

class LinkThread final : public ActivityPort {
 public:
  // How far the link may fall behind the pipeline: about a second at 15 fps.
  static constexpr std::size_t kQueueFrames = 16;
  // Requests waiting for the status thread; each makes at most two replies
  // (the answer and, for a stop, the summary), so the reply queue holds
  // two per request and room for summaries of stops from the status socket.
  static constexpr std::size_t kQueueRequests = 4;
  static constexpr std::size_t kQueueReplies = 16;
  // The latency's window: 10 s at 15 fps.
  static constexpr std::uint64_t kLatencyWindow = 150;

  // `retry_s` <= 0: a failed link stays down until stop.
  LinkThread(std::unique_ptr<hal::RobotLink> link, double retry_s);
  ~LinkThread() override;  // request_stop() and join()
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

  // Status thread only (the consumer of requests, the producer of replies).
  // take_request() gives a request only while the reply queue has room for
  // its answer and summary, so a request taken is always answered.
  bool take_request(hal::ActivityRequest& out) noexcept override;
  void answer(const hal::ActivityRequest& request, hal::RequestResult result) noexcept override;
  // Every activity that stops, whoever stopped it; false (counted) when the
  // reply queue is full.
  bool send_summary(const hal::ActivitySummary& summary) noexcept override;

  // Any thread. Each value is one the counter held; the set is not one
  // atomic snapshot (exact once joined).
  LinkCounters counters() const noexcept;
  std::string_view kind() const noexcept { return link_->kind(); }
  // Any thread: the driver's own counters (hal::RobotLink::report_counters).
  std::size_t driver_counters(std::span<hal::LinkCounter> out) const noexcept { return link_->report_counters(out); }
  bool last_ack(hal::LinkAck& out) const noexcept { return link_->last_ack(out); }

 private:
  void run() noexcept;
  bool pump() noexcept;                                    // publishes until a failure (false) or stop (true)
  bool check(const Status& s, const char* what) noexcept;  // counts and logs a failure
  bool wait_retry() noexcept;                              // false when stopped first
  void discard_queued() noexcept;
  bool exchange() noexcept;      // requests to the status thread, its replies to the link; false on a failure
  void ring() noexcept;          // wakes the link thread
  void keep_summary() noexcept;  // reply_ (a summary) waits for the link to be up
  void take_latencies() noexcept;
  bool stopping() const noexcept { return stop_.load(std::memory_order_acquire); }
  void set_state(LinkState s) noexcept { state_.store(s, std::memory_order_relaxed); }

  std::unique_ptr<hal::RobotLink> link_;
  const double retry_s_;
  std::thread thread_;
  realtime::SpscQueue<hal::LinkFrame, kQueueFrames> queue_;
  hal::LinkFrame frame_{};  // link thread: the frame being published
  realtime::SpscQueue<hal::ActivityRequest, kQueueRequests> requests_;
  realtime::SpscQueue<LinkReply, kQueueReplies> replies_;
  LinkReply reply_{};  // link thread: the reply being sent
  // Link thread: a summary that arrived while the link was down, sent when
  // it is up again (a newer one replaces it).
  LinkReply pending_summary_{};
  bool has_pending_summary_ = false;
  // Link thread: the current and the previous latency window.
  realtime::LatencyHistogram latency_now_, latency_prev_, latency_both_;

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
  std::atomic<std::uint64_t> requests_in_{0}, requests_busy_{0}, answers_lost_{0}, summaries_sent_{0};  // link thread
  std::atomic<std::uint64_t> summaries_replaced_{0};                                                    // link thread
  std::atomic<std::uint64_t> summaries_full_{0};                                                        // status thread
  std::atomic<std::int64_t> latency_p50_{0}, latency_p99_{0}, latency_max_{0};                          // link thread
  std::atomic<std::uint64_t> latency_samples_{0};                                                       // link thread
};

}  // namespace rapport::daemon
