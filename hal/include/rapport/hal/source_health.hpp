// What every camera source keeps of itself: its state, readable from any
// thread, and when it failed, why. The reason is a string, so it is written
// only on the failure path and read by last_error() (STATUS), off the
// real-time path; the state is an atomic the camera thread reads every grab.
#pragma once

#include <atomic>
#include <mutex>
#include <string>

#include "rapport/hal/frame_source.hpp"

namespace rapport::hal {

class SourceHealth {
 public:
  // Acquire: a state seen goes with what was written before it was set.
  SourceState state() const noexcept { return state_.load(std::memory_order_acquire); }
  void set(SourceState s) noexcept { state_.store(s, std::memory_order_release); }
  // Moves `from` to `to` and says so; another state is left as it is.
  bool change(SourceState from, SourceState to) noexcept {
    return state_.compare_exchange_strong(from, to, std::memory_order_acq_rel);
  }

  // Keeps the reason and moves to Failed (for grab() to return).
  GrabStatus fail(std::string message) noexcept;
  // A source that opened again: no reason any more.
  void clear_error();
  std::string last_error() const;

 private:
  std::atomic<SourceState> state_{SourceState::Closed};
  mutable std::mutex mutex_;  // the failure path and last_error() only
  std::string error_;
};

}  // namespace rapport::hal
