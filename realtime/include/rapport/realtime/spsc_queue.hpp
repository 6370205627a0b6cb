// A bounded single-producer single-consumer queue, lock-free and wait-free on
// both sides, in the style of rigtorp/SPSCQueue.
//
// Layout: the producer's index and its cached copy of the consumer's index
// share one cache line; the consumer's index and its cached copy of the
// producer's index share another; the slots start on a third. Each side reads
// the other side's index (a cache miss when it moved) only when its cached
// copy says the queue looks full (producer) or empty (consumer), so in steady
// state a push or pop touches one remote line: the slot itself.
//
// Indices run freely (64-bit, never wrap in practice) and are masked into the
// slot array, so all Capacity slots are usable and full/empty never alias.
//
// Small queues (all slots fit beside the producer's index in one line, e.g.
// 32 one-byte buffer indices) keep the slots on the producer's line: a push
// then dirties one line instead of two and the consumer fetches index and
// data in one miss, which halves the cache-line traffic when the queue runs
// nearly empty (the frame ring's normal state).
//
// Storage is inline (no allocation at all): T slots[Capacity]. Large queues
// of large T belong in a long-lived object, not on a thread's stack.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>

namespace rapport::realtime {

// A fixed 64 rather than std::hardware_destructive_interference_size: GCC
// warns that the latter may change between compiler versions (it is an ABI
// hazard in headers), and 64 is right for every x86-64 and most ARM cores.
inline constexpr std::size_t kCacheLine = 64;

namespace detail {

template <typename T, std::size_t Capacity, bool Packed>
struct SpscLayout;

// Producer's line, consumer's line, then the slots on lines of their own.
template <typename T, std::size_t Capacity>
struct SpscLayout<T, Capacity, false> {
  alignas(kCacheLine) std::atomic<std::size_t> write{0};
  std::size_t read_cache = 0;  // producer's copy of read
  alignas(kCacheLine) std::atomic<std::size_t> read{0};
  std::size_t write_cache = 0;  // consumer's copy of write
  alignas(kCacheLine) T slots[Capacity]{};
  // Keeps whatever follows this object off the last slot's line.
  [[maybe_unused]] char tail_pad[kCacheLine]{};
};

// Small queue: the slots share the producer's line (both are written only by
// the producer); the consumer's line follows.
template <typename T, std::size_t Capacity>
struct SpscLayout<T, Capacity, true> {
  alignas(kCacheLine) std::atomic<std::size_t> write{0};
  std::size_t read_cache = 0;
  T slots[Capacity]{};
  alignas(kCacheLine) std::atomic<std::size_t> read{0};
  std::size_t write_cache = 0;
};

}  // namespace detail

template <typename T, std::size_t Capacity>
class SpscQueue {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "Capacity must be a power of two >= 2");
  static_assert(std::is_default_constructible_v<T>, "slots are constructed up front");
  static_assert(std::is_nothrow_copy_assignable_v<T>, "push/pop copy by assignment and never throw");

 public:
  using value_type = T;
  static constexpr std::size_t capacity() noexcept { return Capacity; }
  // True when the slots live on the producer's cache line (see above).
  static constexpr bool kPacked = sizeof(T) * Capacity + 2 * sizeof(std::size_t) <= kCacheLine;

  SpscQueue() = default;
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  // Producer only. False when full; never blocks.
  bool try_push(const T& value) noexcept {
    // relaxed: write is only ever stored by this (the producer) thread, so
    // we always read our own latest value.
    const std::size_t w = q_.write.load(std::memory_order_relaxed);
    if (w - q_.read_cache == Capacity) {
      // acquire: pairs with the consumer's release store of read in
      // try_pop/pop. It makes the consumer's reads of the slots it freed
      // happen-before our overwrite below, so the two never race.
      q_.read_cache = q_.read.load(std::memory_order_acquire);
      if (w - q_.read_cache == Capacity) return false;
    }
    q_.slots[w & kMask] = value;
    // release: publishes the slot contents written above; pairs with the
    // consumer's acquire load of write.
    q_.write.store(w + 1, std::memory_order_release);
    return true;
  }

  // Consumer only. False when empty; never blocks.
  bool try_pop(T& out) noexcept {
    const T* slot = front();
    if (slot == nullptr) return false;
    out = *slot;
    pop();
    return true;
  }

  // Consumer only: the oldest element in place, or nullptr when empty. Lets a
  // consumer read a large POD without copying it; call pop() when done.
  const T* front() noexcept {
    // relaxed: read is only ever stored by this (the consumer) thread.
    const std::size_t r = q_.read.load(std::memory_order_relaxed);
    if (r == q_.write_cache) {
      // acquire: pairs with the producer's release store of write, so the
      // slot contents it wrote before that store are visible to us.
      q_.write_cache = q_.write.load(std::memory_order_acquire);
      if (r == q_.write_cache) return nullptr;
    }
    return &q_.slots[r & kMask];
  }

  // Consumer only; requires a preceding front() that returned non-null.
  void pop() noexcept {
    // relaxed: our own index, see front().
    const std::size_t r = q_.read.load(std::memory_order_relaxed);
    // release: our reads of the slot (in front()/try_pop) happen-before the
    // producer's reuse of it; pairs with the producer's acquire load of read.
    q_.read.store(r + 1, std::memory_order_release);
  }

  // Any thread; exact only when both sides are quiescent.
  std::size_t size_approx() const noexcept {
    // acquire on read first: the consumer observed write >= r (acquire)
    // before it released read = r, so after synchronising with that store
    // our later load of write cannot see a value below r (read-read
    // coherence) and the difference cannot underflow.
    const std::size_t r = q_.read.load(std::memory_order_acquire);
    // relaxed: any value at least as new as the one the consumer saw will do.
    const std::size_t w = q_.write.load(std::memory_order_relaxed);
    const std::size_t n = w - r;
    return n > Capacity ? Capacity : n;
  }

  bool empty_approx() const noexcept { return size_approx() == 0; }

 private:
  static constexpr std::size_t kMask = Capacity - 1;

  detail::SpscLayout<T, Capacity, kPacked> q_;
};

}  // namespace rapport::realtime
