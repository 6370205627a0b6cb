#include "rapport/hal/frame_source.hpp"
#include "rapport/hal/source_health.hpp"

namespace rapport::hal {

const char* to_string(SourceState s) noexcept {
  switch (s) {
    case SourceState::Closed: return "closed";
    case SourceState::Open: return "open";
    case SourceState::Running: return "running";
    case SourceState::Stopped: return "stopped";
    case SourceState::EndOfStream: return "end-of-stream";
    case SourceState::Failed: return "failed";
  }
  return "?";
}

GrabStatus SourceHealth::fail(std::string message) noexcept {
  {
    std::lock_guard lock(mutex_);
    error_ = std::move(message);
  }
  set(SourceState::Failed);
  return GrabStatus::Error;
}

void SourceHealth::clear_error() {
  std::lock_guard lock(mutex_);
  error_.clear();
}

std::string SourceHealth::last_error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

}  // namespace rapport::hal
