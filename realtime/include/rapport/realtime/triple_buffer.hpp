// Latest-value handoff between one writer and one reader.
//
// Three slots: the writer owns one (back), the reader owns one (front), and
// the third (middle) is in flight. The writer fills back, then swaps it with
// middle in one atomic exchange that also sets a "fresh" bit; the reader,
// when it sees the bit, swaps its front with middle. Each slot is owned by
// exactly one side at any time, so the copies themselves are plain memory
// accesses that never race (unlike a seqlock, this is TSan-clean by
// construction). Neither side waits, loops or locks; the writer may publish
// any number of times between reads and the reader sees only the newest.
#pragma once

#include <atomic>
#include <cstdint>
#include <type_traits>

#include "rapport/realtime/spsc_queue.hpp"  // kCacheLine

namespace rapport::realtime {

template <typename T>
class TripleBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "TripleBuffer carries trivially copyable values");
  static_assert(std::is_default_constructible_v<T>);

 public:
  TripleBuffer() = default;
  explicit TripleBuffer(const T& initial) noexcept {
    for (auto& s : slots_) s.value = initial;
  }
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  // ---- writer thread ----

  // The writer's slot. Its contents are an older value (whatever the reader
  // gave back), not the last one written: overwrite it entirely, then publish().
  T& write_buffer() noexcept { return slots_[back_].value; }

  void publish() noexcept {
    // acq_rel. release: our writes to the back slot happen-before the reader's
    // acquire of it via its exchange. acquire: the slot we get back may be
    // the reader's old front; its reads of that slot (ordered by the reader's
    // release in its exchange) happen-before our next writes into it.
    const std::uint8_t old = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = static_cast<std::uint8_t>(old & kIndexMask);
  }

  void write(const T& value) noexcept {
    write_buffer() = value;
    publish();
  }

  // ---- reader thread ----

  // True when a value newer than the one read() last returned is waiting.
  bool has_new() const noexcept {
    // relaxed: only a hint; read() re-checks with the exchange that orders data.
    return (middle_.load(std::memory_order_relaxed) & kFresh) != 0;
  }

  // The freshest complete value. The reference stays valid (and unchanged)
  // until this reader's next call to read().
  const T& read() noexcept {
    if (has_new()) {
      // acq_rel. acquire: pairs with the writer's release in publish(), so the
      // slot's contents are visible. release: our reads of the old front are
      // done before the writer can get that slot back and overwrite it.
      // The fresh bit is cleared by storing our (plain) front index.
      const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = static_cast<std::uint8_t>(old & kIndexMask);
    }
    return slots_[front_].value;
  }

  T read_copy() noexcept { return read(); }

 private:
  static constexpr std::uint8_t kFresh = 0x4;
  static constexpr std::uint8_t kIndexMask = 0x3;

  struct alignas(kCacheLine) Slot {
    T value{};
  };

  Slot slots_[3]{};
  // The reader and writer each keep their own index on their own line.
  alignas(kCacheLine) std::uint8_t back_ = 0;                // writer only
  alignas(kCacheLine) std::uint8_t front_ = 1;               // reader only
  alignas(kCacheLine) std::atomic<std::uint8_t> middle_{2};  // shared; no fresh bit yet
};

}  // namespace rapport::realtime
