// The controller's activity requests a link driver has read and the daemon
// has not taken yet (hal::RobotLink::next_request()): a fixed ring on the
// link thread alone, so no atomics. A request that finds it full is
// answered Busy by the driver, never queued without bound.
#pragma once

#include <array>
#include <cstddef>

#include "rapport/hal/robot_link.hpp"

namespace rapport::drivers::link {

class RequestInbox {
 public:
  // The daemon takes requests after every publish() and service(), so a few
  // cover a controller that sends a burst between two of them.
  static constexpr std::size_t kCapacity = 4;

  bool push(const hal::ActivityRequest& r) noexcept {
    if (count_ == kCapacity) return false;
    ring_[(head_ + count_) % kCapacity] = r;
    ++count_;
    return true;
  }
  bool pop(hal::ActivityRequest& out) noexcept {
    if (count_ == 0) return false;
    out = ring_[head_];
    head_ = (head_ + 1) % kCapacity;
    --count_;
    return true;
  }
  // On close: a request the daemon never took is not answered (the link that
  // read it is gone; the controller's timeout covers it).
  void clear() noexcept { head_ = count_ = 0; }

 private:
  std::array<hal::ActivityRequest, kCapacity> ring_{};
  std::size_t head_ = 0, count_ = 0;
};

}  // namespace rapport::drivers::link
