// A fixed FIFO of a few values, for what a link driver keeps between its
// calls on the link thread (one thread: no atomics, no allocation):
//   - RequestInbox: the controller's activity requests the daemon has not
//     taken yet (hal::RobotLink::next_request()); one that finds it full is
//     answered Busy by the driver, never queued without bound;
//   - WrittenLog: when each SCORES reached the device (next_written()); the
//     link thread drains it after every call, so it fills only if that
//     thread stalls, and then the oldest records give way (fewer latency
//     samples; no frame is lost).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "rapport/hal/robot_link.hpp"

namespace rapport::drivers::link {

template <typename T, std::size_t N>
class SmallRing {
 public:
  static constexpr std::size_t kCapacity = N;

  bool push(const T& v) noexcept {
    if (count_ == N) return false;
    ring_[(head_ + count_) % N] = v;
    ++count_;
    return true;
  }
  void push_overwriting(const T& v) noexcept {
    if (count_ == N) drop_front();
    (void)push(v);
  }
  bool pop(T& out) noexcept {
    if (count_ == 0) return false;
    out = ring_[head_];
    drop_front();
    return true;
  }
  const T* front() const noexcept { return count_ ? &ring_[head_] : nullptr; }
  void drop_front() noexcept {
    head_ = (head_ + 1) % N;
    --count_;
  }
  void clear() noexcept { head_ = count_ = 0; }

 private:
  std::array<T, N> ring_{};
  std::size_t head_ = 0, count_ = 0;
};

// The daemon takes requests after every publish() and service(), so a few
// cover a controller that sends a burst between two of them.
using RequestInbox = SmallRing<hal::ActivityRequest, 4>;

struct Written {
  std::int64_t capture_wall_ns = 0, written_wall_ns = 0;
};
using WrittenLog = SmallRing<Written, 32>;

// hal::RobotLink::next_written() for a driver that keeps a WrittenLog.
inline bool pop_written(WrittenLog& log, std::int64_t& capture_wall_ns, std::int64_t& written_wall_ns) noexcept {
  Written w;
  if (!log.pop(w)) return false;
  capture_wall_ns = w.capture_wall_ns, written_wall_ns = w.written_wall_ns;
  return true;
}

}  // namespace rapport::drivers::link
