#include "link_thread.hpp"

#include <algorithm>
#include <chrono>
#include <string>

#include "rapport/daemon/log.hpp"
#include "rapport/hal/clock.hpp"
#include "rapport/realtime/rt_setup.hpp"

namespace rapport::daemon {

namespace {

// The longest the thread sleeps while the link is down without looking at
// the stop flag: what "prompt" means for a stop during a retry wait.
constexpr auto kDownSlice = std::chrono::milliseconds(10);
// A queued frame this much older than now, with a newer one behind it, is
// not sent (see pump()).
constexpr std::int64_t kStaleNs = 500'000'000;
// Longer than this from capture to the wire is no latency but a clock step.
constexpr std::int64_t kMaxLatencyNs = 60'000'000'000;
// A link that stays down repeats its failure in the log this often.
constexpr std::int64_t kLogRepeatNs = 60'000'000'000;

// One writer per counter (see the header): a relaxed load and store.
void bump(std::atomic<std::uint64_t>& c) noexcept {
  c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
}

}  // namespace

const char* to_string(LinkState s) noexcept {
  switch (s) {
    case LinkState::Idle: return "idle";
    case LinkState::Opening: return "opening";
    case LinkState::Up: return "up";
    case LinkState::Down: return "down";
    case LinkState::Stopped: return "stopped";
  }
  return "?";
}

LinkThread::LinkThread(std::unique_ptr<hal::RobotLink> link, double retry_s)
    : link_(std::move(link)), retry_s_(retry_s), serviced_(link_->service_period().count() > 0) {}

LinkThread::~LinkThread() {
  request_stop();
  join();
}

void LinkThread::start() {
  if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
}

void LinkThread::request_stop() noexcept {
  // release: pairs with stopping()'s acquire.
  stop_.store(true, std::memory_order_release);
  // Rings the bell as offer() does (release, so a thread that sees the new
  // bell sees the stop); an RMW, since offer() rings it from another thread.
  bell_.fetch_add(1, std::memory_order_release);
  bell_.notify_one();
  if (serviced_) wake_.release();
}

void LinkThread::join() {
  if (thread_.joinable()) thread_.join();
}

bool LinkThread::offer(const hal::LinkFrame& frame) noexcept {
  bump(offered_);
  if (!queue_.try_push(frame)) {
    bump(full_);
    return false;
  }
  // The bell changes after the push. The link thread reads the bell (acquire)
  // before it looks at the queue: if it read the new value, this release
  // makes the push visible to its look; if the old one, its wait() finds the
  // bell moved and returns at once. Either way no wake-up is lost.
  // notify_one() makes a syscall (FUTEX_WAKE, which never blocks) only when
  // the thread is asleep: libstdc++ counts waiters.
  ring();
  return true;
}

void LinkThread::ring() noexcept {
  bell_.fetch_add(1, std::memory_order_release);
  bell_.notify_one();
  if (serviced_) wake_.release();
}

bool LinkThread::take_request(hal::ActivityRequest& out) noexcept {
  // size_approx() from the producer's side can only overstate the queue
  // (the consumer's pops may not be visible yet): the room is really there.
  if (replies_.size_approx() + 2 > kQueueReplies) return false;
  return requests_.try_pop(out);
}

void LinkThread::answer(const hal::ActivityRequest& request, hal::RequestResult result) noexcept {
  LinkReply r;
  r.request = request;
  r.result = result;
  (void)replies_.try_push(r);  // take_request() left room for it
  ring();
}

bool LinkThread::send_summary(const hal::ActivitySummary& summary) noexcept {
  LinkReply r;
  r.is_summary = true;
  r.summary = summary;
  if (!replies_.try_push(r)) {
    bump(summaries_full_);
    return false;
  }
  ring();
  return true;
}

LinkCounters LinkThread::counters() const noexcept {
  // relaxed throughout: statistics only, see the header.
  LinkCounters c;
  c.offered = offered_.load(std::memory_order_relaxed);
  c.published = published_.load(std::memory_order_relaxed);
  c.dropped = full_.load(std::memory_order_relaxed) + lost_.load(std::memory_order_relaxed);
  c.errors = errors_.load(std::memory_order_relaxed);
  c.opens = opens_.load(std::memory_order_relaxed);
  c.requests = requests_in_.load(std::memory_order_relaxed);
  c.requests_busy = requests_busy_.load(std::memory_order_relaxed);
  c.answers_lost = answers_lost_.load(std::memory_order_relaxed);
  c.summaries_sent = summaries_sent_.load(std::memory_order_relaxed);
  c.summaries_lost = summaries_replaced_.load(std::memory_order_relaxed) +
                     summaries_full_.load(std::memory_order_relaxed);
  c.latency_p50_ns = latency_p50_.load(std::memory_order_relaxed);
  c.latency_p99_ns = latency_p99_.load(std::memory_order_relaxed);
  c.latency_max_ns = latency_max_.load(std::memory_order_relaxed);
  c.latency_samples = latency_samples_.load(std::memory_order_relaxed);
  c.state = state_.load(std::memory_order_relaxed);
  return c;
}

void LinkThread::run() noexcept {
  (void)realtime::set_thread_name("rapport-link");
  const std::string_view kind = link_->kind();
  const int n = static_cast<int>(kind.size());
  std::string last_error;
  std::int64_t last_logged_ns = 0;
  std::uint64_t unlogged = 0;
  while (!stopping()) {
    set_state(LinkState::Opening);
    // Failures are logged on this thread, never the pipeline's: the first,
    // then only a new reason or a reminder a minute on, so an unplugged
    // device retried every retry_s does not fill the journal.
    if (Status s = link_->open(); !s) {
      bump(errors_);
      const std::int64_t now = hal::mono_ns();
      if (s.message() != last_error || now - last_logged_ns >= kLogRepeatNs) {
        if (unlogged == 0) LOG_WARN("link %.*s: open failed: %s", n, kind.data(), s.message().c_str());
        else
          LOG_WARN("link %.*s: open failed: %s (%llu more attempts failed since the last report)", n, kind.data(),
                   s.message().c_str(), static_cast<unsigned long long>(unlogged));
        last_error = s.message();
        last_logged_ns = now;
        unlogged = 0;
      } else {
        ++unlogged;
      }
      set_state(LinkState::Down);
      if (!wait_retry()) break;
      continue;
    }
    last_error.clear();
    unlogged = 0;
    bump(opens_);
    LOG_INFO("link %.*s: up", n, kind.data());
    set_state(LinkState::Up);
    const bool stopped = pump();
    link_->close();
    if (stopped) break;
    set_state(LinkState::Down);
    if (!wait_retry()) break;
  }
  discard_queued();
  set_state(LinkState::Stopped);
}

bool LinkThread::pump() noexcept {
  using clock = std::chrono::steady_clock;
  const auto period = link_->service_period();
  auto next_service = clock::now() + period;
  for (;;) {
    // acquire: pairs with offer()'s and request_stop()'s release ring.
    const std::uint32_t seen = bell_.load(std::memory_order_acquire);
    // Copied out before publishing, so the frame's slot is free while a slow
    // link works: the pipeline keeps all kQueueFrames to run ahead in.
    while (queue_.try_pop(frame_)) {
      // Back from a stall, the backlog is old news: a frame that a newer one
      // follows and that is older than kStaleNs is dropped (counted), so the
      // controller gets fresh scores at once instead of a second of old ones.
      if (frame_.capture_wall_ns > 0 && queue_.front() && hal::wall_ns() - frame_.capture_wall_ns > kStaleNs) {
        bump(lost_);
        continue;
      }
      if (!check(link_->publish(frame_), "publish")) {
        bump(lost_);
        return false;
      }
      bump(published_);
      if (!exchange()) return false;
      if (stopping()) return true;
    }
    if (!exchange()) return false;
    if (stopping()) return true;
    if (period.count() <= 0) {
      bell_.wait(seen, std::memory_order_acquire);
      continue;
    }
    // A serviced link needs a wait with a timeout, which the bell lacks: the
    // semaphore is rung beside it. Its count only says "look again".
    if (const auto now = clock::now(); now >= next_service) {
      if (!check(link_->service(), "service") || !exchange()) return false;
      next_service = now + period;
    }
    if (wake_.try_acquire_for(next_service - clock::now()))
      while (wake_.try_acquire()) {
      }
  }
}

bool LinkThread::check(const Status& s, const char* what) noexcept {
  if (s) return true;
  bump(errors_);
  const std::string_view kind = link_->kind();
  LOG_WARN("link %.*s: %s failed: %s; closed", static_cast<int>(kind.size()), kind.data(), what, s.message().c_str());
  return false;
}

bool LinkThread::wait_retry() noexcept {
  using clock = std::chrono::steady_clock;
  const bool never = retry_s_ <= 0.0;
  const auto until = clock::now() +
                     std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(never ? 0.0 : retry_s_));
  while (!stopping()) {
    discard_queued();
    const auto now = clock::now();
    if (!never && now >= until) return true;
    std::this_thread::sleep_for(never ? clock::duration(kDownSlice)
                                      : std::min<clock::duration>(kDownSlice, until - now));
  }
  return false;
}

void LinkThread::take_latencies() noexcept {
  std::int64_t captured = 0, written = 0;
  std::uint64_t n = 0;
  while (link_->next_written(captured, written)) {
    // A frame without a capture time (a test's, a source's without a clock)
    // or one stamped by a clock that stepped has no latency to speak of.
    if (captured <= 0 || written < captured || written - captured > kMaxLatencyNs) continue;
    ++n;
    latency_now_.record(written - captured);
    if (latency_now_.count() >= kLatencyWindow) {
      latency_prev_ = latency_now_;
      latency_now_.reset();
    }
  }
  if (n == 0) return;
  latency_both_ = latency_prev_;
  latency_both_.merge(latency_now_);
  latency_p50_.store(latency_both_.p50_ns(), std::memory_order_relaxed);
  latency_p99_.store(latency_both_.p99_ns(), std::memory_order_relaxed);
  latency_max_.store(latency_both_.max_ns(), std::memory_order_relaxed);
  latency_samples_.store(latency_samples_.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
}

bool LinkThread::exchange() noexcept {
  take_latencies();
  // A summary kept while the link was down goes first: it is older.
  if (has_pending_summary_) {
    if (!check(link_->send_summary(pending_summary_.summary), "send_summary")) return false;
    has_pending_summary_ = false;
    bump(summaries_sent_);
  }
  hal::ActivityRequest r;
  while (link_->next_request(r)) {
    bump(requests_in_);
    if (requests_.try_push(r)) continue;
    bump(requests_busy_);
    if (!check(link_->answer(r, hal::RequestResult::Busy), "answer")) return false;
  }
  while (replies_.try_pop(reply_)) {
    if (!reply_.is_summary) {
      if (!check(link_->answer(reply_.request, reply_.result), "answer")) return false;
      continue;
    }
    if (!check(link_->send_summary(reply_.summary), "send_summary")) {
      keep_summary();  // sent again once the link is back
      return false;
    }
    bump(summaries_sent_);
  }
  return true;
}

void LinkThread::keep_summary() noexcept {
  if (has_pending_summary_) bump(summaries_replaced_);
  pending_summary_ = reply_;
  has_pending_summary_ = true;
}

void LinkThread::discard_queued() noexcept {
  while (queue_.front()) {
    queue_.pop();
    bump(lost_);
  }
  // An answer belongs to the connection that asked; a summary waits for the
  // next one.
  while (replies_.try_pop(reply_)) {
    if (reply_.is_summary) keep_summary();
    else bump(answers_lost_);
  }
}

}  // namespace rapport::daemon
