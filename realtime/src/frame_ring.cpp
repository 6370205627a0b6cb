#include "rapport/realtime/frame_ring.hpp"

#include <linux/futex.h>
#include <linux/membarrier.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdlib>
#include <ctime>

#include "rapport/hal/clock.hpp"

namespace rapport::realtime {

namespace {

inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield" ::: "memory");
#endif
}

std::uint32_t* futex_word(std::atomic<std::uint32_t>& a) noexcept {
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free);
  return reinterpret_cast<std::uint32_t*>(&a);
}

// Sleeps while *word == expected, at most `ns`. Spurious returns are fine:
// the caller re-checks its condition.
void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t expected, std::int64_t ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  syscall(SYS_futex, futex_word(word), FUTEX_WAIT_PRIVATE, expected, &ts, nullptr, 0);
}

void futex_wake(std::atomic<std::uint32_t>& word) noexcept {
  syscall(SYS_futex, futex_word(word), FUTEX_WAKE_PRIVATE, 1, nullptr, nullptr, 0);
}

// Registers this process for private expedited membarrier (once). False when
// the kernel or a seccomp filter does not offer it.
bool membarrier_ready() noexcept {
  static const bool ok = [] {
    const long cmds = syscall(SYS_membarrier, MEMBARRIER_CMD_QUERY, 0, 0);
    if (cmds < 0 || (cmds & MEMBARRIER_CMD_PRIVATE_EXPEDITED) == 0) return false;
    return syscall(SYS_membarrier, MEMBARRIER_CMD_REGISTER_PRIVATE_EXPEDITED, 0, 0) == 0;
  }();
  return ok;
}

// A full memory barrier on every running thread of this process (by IPI), so
// the thread calling it pairs with threads that use only a compiler barrier.
bool membarrier_all() noexcept { return syscall(SYS_membarrier, MEMBARRIER_CMD_PRIVATE_EXPEDITED, 0, 0) == 0; }

}  // namespace

FrameRing::FrameRing(std::uint32_t buffers, cv::Size size, bool with_truth) {
  if (!init(buffers, size, with_truth)) std::abort();
}

bool FrameRing::init(std::uint32_t buffers, cv::Size size, bool with_truth) {
  if (initialized() || buffers < 2 || buffers > kMaxBuffers || size.width <= 0 || size.height <= 0) return false;
  frames_.resize(buffers);
  for (auto& f : frames_) f.allocate(size, with_truth);
  scratch_.allocate(size, with_truth);
  for (std::uint32_t i = 0; i < buffers; ++i) (void)free_.try_push(static_cast<Index>(i));
  // RAPPORT_NO_MEMBARRIER=1 keeps membarrier's IPIs off the CPUs (e.g.
  // isolated ones) at the price of a locked instruction per publish.
  const char* no_mb = std::getenv("RAPPORT_NO_MEMBARRIER");
  asymmetric_ = !(no_mb != nullptr && no_mb[0] == '1') && membarrier_ready();
  // init() runs before the threads start; thread creation orders it for them.
  return true;
}

void FrameRing::wake_slow() noexcept {
  // relaxed: the futex word carries no data; the kernel compares it
  // atomically with the waiter's expected value, so a wake between the
  // consumer's check and its futex_wait makes the wait return at once.
  wake_seq_.fetch_add(1, std::memory_order_relaxed);
  futex_wake(wake_seq_);
}

// The sleep/wake handshake is a store->load (Dekker) pattern: the producer
// stores the queue index then loads sleeping_; the consumer stores
// sleeping_ = 1 then loads the queue index. Each side needs a StoreLoad
// barrier between its store and its load, or both loads could miss the other
// side's store and the consumer would sleep on a frame (until its timeout).
// Publishing happens every frame and sleeping only when the ring is empty, so
// the barrier is made asymmetric: the producer issues only a compiler barrier
// and the consumer, before it sleeps, runs membarrier(PRIVATE_EXPEDITED),
// which executes a full barrier on every CPU running one of our threads. That
// orders the producer's store before its load whenever the two could
// interleave. Without membarrier both sides use acq_rel RMWs on sleeping_
// (the consumer an exchange, the producer a fetch_add of 0) whose total
// order gives the same guarantee at the cost of a locked instruction per frame.
// The producer's half is FrameRing::wake_consumer() in the header.
bool FrameRing::wait_for_frame(std::chrono::nanoseconds timeout) noexcept {
  // A short spin catches a frame that is about to land without a syscall;
  // kept small because the cores are shared.
  constexpr int kSpins = 256;
  for (int i = 0; i < kSpins; ++i) {
    if (ready_.size_approx() != 0) return true;
    cpu_relax();
  }
  const std::int64_t deadline = hal::mono_ns() + timeout.count();
  for (;;) {
    if (ready_.size_approx() != 0) return true;
    std::int64_t left = deadline - hal::mono_ns();
    if (left <= 0) return false;
    // relaxed: the value only needs to be one the kernel can compare; see wake_slow().
    const std::uint32_t seq = wake_seq_.load(std::memory_order_relaxed);
    // The consumer's half of the handshake above.
    bool paired = true;
    if (asymmetric_) {
      // relaxed: membarrier() orders it against the producer's push.
      sleeping_.store(1, std::memory_order_relaxed);
      // Cannot fail once registered; if it ever did, sleep only briefly.
      paired = membarrier_all();
    } else {
      // acq_rel: pairs with the producer's fetch_add(0), see above.
      sleeping_.exchange(1, std::memory_order_acq_rel);
    }
    if (!paired && left > 1'000'000) left = 1'000'000;
    if (ready_.size_approx() == 0) futex_wait(wake_seq_, seq, left);
    if (asymmetric_) {
      // relaxed: a stale 1 seen by the producer only costs it a spurious wake.
      sleeping_.store(0, std::memory_order_relaxed);
    } else {
      // An RMW, not a store: a plain store would end the release sequence of
      // the producer's fetch_add, and our next exchange(1) could then miss
      // its push. With only RMWs on sleeping_, every later exchange
      // synchronises with every earlier fetch_add.
      sleeping_.exchange(0, std::memory_order_acq_rel);
    }
  }
}

FrameRingCounters FrameRing::counters() const noexcept {
  // relaxed: statistics only. Each value is one the counter really held, but
  // the four are not one atomic snapshot; the invariant is exact when quiet.
  FrameRingCounters c;
  c.delivered = delivered_.load(std::memory_order_relaxed);
  c.skipped = skipped_.load(std::memory_order_relaxed);
  c.dropped = dropped_.load(std::memory_order_relaxed);
  c.produced = produced_.load(std::memory_order_relaxed);
  return c;
}

}  // namespace rapport::realtime
