// The camera -> pipeline handoff: a fixed pool of preallocated stereo frames
// circulating between one producer (the camera thread) and one consumer.
//
// Two SPSC queues of buffer indices: `ready` (producer -> consumer, published
// frames, oldest first) and `free` (consumer -> producer, buffers to refill).
// Every buffer is allocated in init(); afterwards nothing allocates, locks or
// blocks, except wait_for_frame(), which the consumer calls on purpose and
// which sleeps on a futex with a bounded timeout.
//
// Accounting (each frame the camera delivers is counted exactly once):
//   produced  = frames the producer grabbed (published or dropped)
//   dropped   = no free buffer: the producer grabbed into scratch and discarded
//   skipped   = acquire_latest() passed over an older queued frame
//   delivered = handed to the consumer by acquire_latest()/acquire_next()
//   produced == dropped + skipped + delivered once the ready queue is drained.
//
// Sizing: with N buffers and a consumer holding one, up to N-1 frames queue;
// when the consumer falls behind the producer drops the newest until it
// releases, so keep N small (4-8) for low latency.
#pragma once

#include <atomic>
#include <cassert>
#include <chrono>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "rapport/hal/stereo_frame.hpp"
#include "rapport/realtime/spsc_queue.hpp"

namespace rapport::realtime {

struct FrameRingCounters {
  std::uint64_t produced = 0;
  std::uint64_t dropped = 0;
  std::uint64_t skipped = 0;
  std::uint64_t delivered = 0;
};

class FrameRing {
 public:
  // Buffer indices are bytes, so both queues fit one cache line per side.
  static constexpr std::uint32_t kMaxBuffers = 32;

  FrameRing() = default;
  // Same as default construction followed by init(); aborts on bad arguments.
  FrameRing(std::uint32_t buffers, cv::Size size, bool with_truth);
  FrameRing(const FrameRing&) = delete;
  FrameRing& operator=(const FrameRing&) = delete;

  // Start-up only (allocates). 2 <= buffers <= kMaxBuffers. Also allocates
  // the producer's scratch frame. Returns false on bad arguments or if
  // already initialised.
  bool init(std::uint32_t buffers, cv::Size size, bool with_truth);
  bool initialized() const noexcept { return !frames_.empty(); }
  std::uint32_t buffer_count() const noexcept { return static_cast<std::uint32_t>(frames_.size()); }

  // ---- producer (camera thread) ----

  // A free buffer, or nullptr when the consumer holds or has queued them all.
  hal::StereoFrame* try_acquire() noexcept;
  // A free buffer, or else the preallocated scratch frame, so the camera can
  // always grab (keeping the hardware queue flowing). Never nullptr.
  // publish() of the scratch frame counts a drop.
  hal::StereoFrame* acquire_or_scratch() noexcept;
  bool is_scratch(const hal::StereoFrame* f) const noexcept { return f == &scratch_; }
  hal::StereoFrame& scratch() noexcept { return scratch_; }
  // Hands a filled buffer (from try_acquire/acquire_or_scratch) to the consumer.
  void publish(hal::StereoFrame* frame) noexcept;
  // The producer grabbed a frame it could not queue (try_acquire gave nullptr).
  void count_drop() noexcept;

  // ---- consumer ----

  // The freshest published frame, or nullptr. Older queued frames go straight
  // back to the free list and count as skipped. Bounded: at most N pops.
  hal::StereoFrame* acquire_latest() noexcept {
    return acquire_latest([](const hal::StereoFrame&) noexcept {});
  }
  // As above; on_skip(const StereoFrame&) sees each skipped frame just before
  // its buffer returns to the producer (e.g. to log or record it).
  template <typename OnSkip>
  hal::StereoFrame* acquire_latest(OnSkip&& on_skip) noexcept;
  // The oldest published frame (FIFO, nothing skipped), or nullptr.
  hal::StereoFrame* acquire_next() noexcept;
  // Gives a frame from acquire_latest()/acquire_next() back to the producer.
  void release(hal::StereoFrame* frame) noexcept;

  // Waits until a published frame is queued, at most `timeout`. True when
  // one is ready. Spins briefly, then sleeps on a futex; the producer wakes
  // it only if it is actually sleeping. Consumer only.
  bool wait_for_frame(std::chrono::nanoseconds timeout) noexcept;

  // ---- any thread ----
  FrameRingCounters counters() const noexcept;
  std::size_t queued_approx() const noexcept { return ready_.size_approx(); }
  // True when publish() pairs with the sleeping consumer through membarrier()
  // (no barrier per frame); false: the locked-RMW fallback, used when the
  // kernel lacks membarrier or RAPPORT_NO_MEMBARRIER=1 was set at init().
  bool uses_membarrier() const noexcept { return asymmetric_; }

 private:
  using Index = std::uint8_t;
  using IndexQueue = SpscQueue<Index, kMaxBuffers>;
  static_assert(IndexQueue::kPacked, "index queues are meant to be one line per side");

  Index index_of(const hal::StereoFrame* f) const noexcept;
  void wake_consumer() noexcept;
  void wake_slow() noexcept;  // the futex wake, out of line
  // Single-writer counter: a plain load + store instead of a locked RMW.
  // relaxed: the counters are statistics; no other data is published through them.
  static void bump(std::atomic<std::uint64_t>& c) noexcept {
    c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }

  // Read-only after init(), so this line stays shared by both threads.
  alignas(kCacheLine) std::vector<hal::StereoFrame> frames_;  // sized once in init()
  bool asymmetric_ = false;                                   // membarrier() available: see wake_consumer()
  // Producer only; its own lines so drops do not disturb the line above.
  alignas(kCacheLine) hal::StereoFrame scratch_;

  IndexQueue ready_;  // producer -> consumer
  IndexQueue free_;   // consumer -> producer

  // Producer-written line.
  alignas(kCacheLine) std::atomic<std::uint64_t> produced_{0};
  std::atomic<std::uint64_t> dropped_{0};
  // Consumer-written line.
  alignas(kCacheLine) std::atomic<std::uint64_t> skipped_{0};
  std::atomic<std::uint64_t> delivered_{0};
  // The sleep/wake handshake. Written only around a sleep, but read by the
  // producer on every publish, so it must not share a line with anything
  // written per frame.
  alignas(kCacheLine) std::atomic<std::uint32_t> sleeping_{0};  // consumer: 1 while it may futex_wait
  std::atomic<std::uint32_t> wake_seq_{0};                      // the futex word; producer bumps it only to wake
};

template <typename OnSkip>
hal::StereoFrame* FrameRing::acquire_latest(OnSkip&& on_skip) noexcept {
  Index latest = 0;
  if (!ready_.try_pop(latest)) return nullptr;
  // Bounded by the number of buffers: at most N indices are ever in circulation.
  Index newer = 0;
  for (std::size_t n = 0; n < frames_.size() && ready_.try_pop(newer); ++n) {
    on_skip(static_cast<const hal::StereoFrame&>(frames_[latest]));
    bump(skipped_);
    // Cannot fail: free_ has room for every buffer.
    (void)free_.try_push(latest);
    latest = newer;
  }
  bump(delivered_);
  return &frames_[latest];
}

// The per-frame calls are inline: each is a handful of instructions.

inline FrameRing::Index FrameRing::index_of(const hal::StereoFrame* f) const noexcept {
  const auto i = static_cast<std::size_t>(f - frames_.data());
  assert(f >= frames_.data() && i < frames_.size() && "frame does not belong to this ring");
  return static_cast<Index>(i);
}

inline hal::StereoFrame* FrameRing::try_acquire() noexcept {
  Index i = 0;
  if (!free_.try_pop(i)) return nullptr;
  return &frames_[i];
}

inline hal::StereoFrame* FrameRing::acquire_or_scratch() noexcept {
  hal::StereoFrame* f = try_acquire();
  return f != nullptr ? f : &scratch_;
}

inline void FrameRing::count_drop() noexcept {
  bump(produced_);
  bump(dropped_);
}

inline void FrameRing::publish(hal::StereoFrame* frame) noexcept {
  if (frame == &scratch_) {
    count_drop();
    return;
  }
  // Counted before the push, so a consumer that received this frame (via the
  // release/acquire pair on the queue index) also sees produced >= delivered.
  bump(produced_);
  // Cannot fail: at most N indices circulate and ready_ holds kMaxBuffers >= N.
  (void)ready_.try_push(index_of(frame));
  wake_consumer();
}

// Our half of the sleep/wake handshake; the reasoning is in frame_ring.cpp
// above wait_for_frame().
inline void FrameRing::wake_consumer() noexcept {
  std::uint32_t sleeping = 0;
  if (asymmetric_) {
    // Compiler barrier only; the consumer's membarrier() supplies the CPU
    // barrier. relaxed: ordered by that pairing.
    std::atomic_signal_fence(std::memory_order_seq_cst);
    sleeping = sleeping_.load(std::memory_order_relaxed);
  } else {
    // acq_rel RMW (a no-op add): RMWs on sleeping_ are totally ordered, so
    // either it reads the consumer's exchange(1), or it comes first and its
    // release makes our push visible to the consumer's check after its
    // exchange. (An RMW rather than a fence: TSan does not model fences.)
    sleeping = sleeping_.fetch_add(0, std::memory_order_acq_rel);
  }
  if (sleeping != 0) wake_slow();
}

inline hal::StereoFrame* FrameRing::acquire_next() noexcept {
  Index i = 0;
  if (!ready_.try_pop(i)) return nullptr;
  bump(delivered_);
  return &frames_[i];
}

inline void FrameRing::release(hal::StereoFrame* frame) noexcept {
  if (frame == nullptr) return;
  // Cannot fail: free_ has room for every buffer.
  (void)free_.try_push(index_of(frame));
}

}  // namespace rapport::realtime
